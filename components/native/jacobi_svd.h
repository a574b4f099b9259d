/*
 * The one-sided (Hestenes) Jacobi rotations of a small square matrix, shared by
 * null_vector.c and singular_values.c: pairs of columns of U = A V are rotated until
 * every pair is orthogonal to working precision; the columns are then U Sigma (their
 * norms the singular values) and V holds the right singular vectors.
 */
#ifndef MCOSIM_JACOBI_SVD_H
#define MCOSIM_JACOBI_SVD_H

#define JACOBI_SVD_MAX 8
/* Sweeps of rotations at most: the method converges quadratically, a 3 x 3 matrix in
 * under ten. */
#define JACOBI_SVD_SWEEPS 60

/* Orthogonalise the columns of u (n x n, row-major, 1 <= n <= JACOBI_SVD_MAX, in place),
 * applying the same rotations to v unless it is NULL (v = I at the start gives A's right
 * singular vectors). Returns 1 when every pair is orthogonal, 0 after JACOBI_SVD_SWEEPS
 * sweeps without. */
int jacobi_orthogonalize(int n, double *u, double *v);

#endif

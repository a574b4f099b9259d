/*
 * The symmetric-definite generalised eigenproblem A x = w B x (scipy.linalg.eigh(A, B)'s
 * twin): Cholesky B = L L^T, the cyclic Jacobi method on L^-1 A L^-T, x = L^-T y; the
 * eigenvalues ascending, the eigenvectors B-orthonormal (x^T B x = 1), each up to its
 * sign.
 */
#ifndef MCOSIM_SYMMETRIC_EIGEN_H
#define MCOSIM_SYMMETRIC_EIGEN_H

#define SYMMETRIC_EIGEN_MAX 16

/* A, B (n x n, row-major, symmetric, B positive definite, 1 <= n <= SYMMETRIC_EIGEN_MAX)
 * -> w (n), x (n x n, the eigenvectors in its columns). Returns 0, or -1 for n out of
 * range, a B that is not positive definite, or no convergence. */
int symmetric_eigen(int n, const double *a, const double *b, double *w, double *x);

#endif

/*
 * Small dense linear algebra for the native models (the numpy.linalg calls of the Python
 * components): row-major matrices of at most DENSE_MAX rows.
 */
#ifndef MCOSIM_DENSE_H
#define MCOSIM_DENSE_H

#define DENSE_MAX 32

/* x = A^-1 b by LU factorisation with partial pivoting (numpy.linalg.solve, LAPACK
 * dgesv: the row of the largest |a| in the column, the first of equals); a (n x n) and b
 * (n) are overwritten, b with x. Returns 0, or -1 for an exactly singular a (numpy raises
 * LinAlgError "Singular matrix") or n out of 1..DENSE_MAX. */
int dense_solve(int n, double *a, double *b);

/* det A (numpy.linalg.det: the LU factors of dense_solve, the determinant as numpy
 * forms it, sign * exp(sum log |u_ii|)); a (n x n, 1..DENSE_MAX) is overwritten; 0 for an
 * exactly singular a. */
double dense_determinant(int n, double *a);

/* y = A x for A (rows x columns). */
void dense_multiply(int rows, int columns, const double *a, const double *x, double *y);

#endif

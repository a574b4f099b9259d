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

/* dense_solve in two parts, for several right-hand sides of one matrix: a (n x n) is
 * overwritten by its LU factorisation with partial pivoting and pivots (n) by its row
 * interchanges (LAPACK dgetrf); -1 as dense_solve. Then b (n) is overwritten with
 * x = A^-1 b (dgetrs). Each x is bit for bit dense_solve's of a copy of a and b. */
int dense_factor(int n, double *a, int *pivots);
void dense_solve_factored(int n, const double *lu, const int *pivots, double *b);

/* det a (numpy.linalg.det: sign * exp(sum log |u_ii|) of the LU factorisation with
 * partial pivoting, the sign from the interchanges and the pivots); a (n x n, n in
 * 1..DENSE_MAX) is overwritten. 0 for an exactly singular a. */
double dense_determinant(int n, double *a);

/* y = A x for A (rows x columns). */
void dense_multiply(int rows, int columns, const double *a, const double *x, double *y);

#endif

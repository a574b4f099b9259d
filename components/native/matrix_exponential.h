/*
 * The matrix exponential by scaling and squaring with a Pade approximant (Al-Mohy &
 * Higham 2009, "A new scaling and squaring algorithm for the matrix exponential", SIAM
 * J. Matrix Anal. Appl. 31(3), Algorithm 5.1): the twin of scipy.linalg.expm for a full
 * matrix, with the same choices (exact 1-norms of the powers, the degree m of 3, 5, 7,
 * 9, 13 and the squarings s), so the two agree to round-off. scipy's special cases of a
 * diagonal or triangular matrix are not made.
 */
#ifndef MCOSIM_MATRIX_EXPONENTIAL_H
#define MCOSIM_MATRIX_EXPONENTIAL_H

#define MATRIX_EXPONENTIAL_MAX 16

/* e = exp(a), both n x n row-major, 1 <= n <= MATRIX_EXPONENTIAL_MAX; the degree and
 * squarings used in *degree, *squarings (if not NULL). Returns 0, or -1 for n out of
 * range or a singular Pade denominator (a not finite). */
int matrix_exponential(int n, const double *a, double *e, int *degree, int *squarings);

#endif

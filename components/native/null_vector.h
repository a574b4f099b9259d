/*
 * The null vector of a (numerically) singular square matrix: its right singular vector
 * of the smallest singular value (numpy.linalg.svd's vt[-1], up to the sign), by the
 * one-sided Jacobi method (Hestenes), accurate to round-off relative to the matrix.
 */
#ifndef MCOSIM_NULL_VECTOR_H
#define MCOSIM_NULL_VECTOR_H

#include "jacobi_svd.h"

#define NULL_VECTOR_MAX JACOBI_SVD_MAX

/* The unit vector v (n) of A (n x n, row-major, 1 <= n <= NULL_VECTOR_MAX) with the
 * smallest |A v|; 0, or -1 for n out of range or no convergence. */
int null_vector(int n, const double *a, double *v);

#endif

/*
 * Singular values and the 2-norm condition number of a small square matrix (the
 * numpy.linalg.svd(..., compute_uv=False) and numpy.linalg.cond calls of the Python
 * components), row-major, at most SINGULAR_VALUES_MAX rows.
 */
#ifndef MCOSIM_SINGULAR_VALUES_H
#define MCOSIM_SINGULAR_VALUES_H

#include "jacobi_svd.h"

#define SINGULAR_VALUES_MAX JACOBI_SVD_MAX

/* The singular values of a (n x n), largest first, into sigma (n), by one-sided
 * (Hestenes) Jacobi rotations of the columns: each to within a few eps |a| of LAPACK's.
 * Returns 0, or -1 for n out of 1..SINGULAR_VALUES_MAX. */
int singular_values(int n, const double *a, double *sigma);

/* numpy.linalg.cond(a): sigma_max / sigma_min, inf for a singular a; NaN for an a with
 * a non-finite entry or n out of range. */
double condition_number(int n, const double *a);

#endif

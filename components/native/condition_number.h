/*
 * The 2-norm condition number of a small square matrix (numpy.linalg.cond with p = None:
 * the ratio of its largest to its smallest singular value), for the native models.
 */
#ifndef MCOSIM_CONDITION_NUMBER_H
#define MCOSIM_CONDITION_NUMBER_H

/* sigma_max / sigma_min of a (n x n, row-major, n in 1..DENSE_MAX; not changed): inf for
 * a singular a (numpy divides by a zero singular value). The singular values are the
 * column norms after one-sided Jacobi rotations (Hestenes), which find each one to high
 * relative accuracy; LAPACK's dgesdd, which numpy calls, is accurate to eps * sigma_max,
 * so the two agree to about eps * cond (module docstring of the tests). */
double condition_number(int n, const double *a);

#endif

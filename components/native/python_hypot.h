/*
 * math.hypot(x, y) as CPython (3.8 and later) computes it, for the native models whose
 * Python twin calls it: the scaled sum of exactly split squares with a differential
 * correction (CPython's vector_norm), correctly rounded in nearly all cases where the C
 * library's hypot is not always (it differs in the last bit for about 0.6 % of inputs).
 */
#ifndef MCOSIM_PYTHON_HYPOT_H
#define MCOSIM_PYTHON_HYPOT_H

/* sqrt(x^2 + y^2): inf if either is infinite, else NaN if either is NaN. */
double python_hypot(double x, double y);

#endif

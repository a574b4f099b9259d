/*
 * Gauss-Legendre quadrature (numpy.polynomial.legendre.leggauss's twin): the n nodes on
 * [-1, 1], ascending, and their weights.
 */
#ifndef MCOSIM_GAUSS_LEGENDRE_H
#define MCOSIM_GAUSS_LEGENDRE_H

#define GAUSS_LEGENDRE_MAX 128

/* The nodes (the roots of the Legendre polynomial P_n, by Newton's method to
 * convergence, then numpy's one Newton step) and the weights as numpy forms them,
 * 1 / (P_(n-1)(x) P_n'(x)) (2 / ((1 - x^2) P_n'(x)^2) to a constant factor), both made
 * symmetric, the weights scaled to sum to 2. 1 <= n <= GAUSS_LEGENDRE_MAX. */
void gauss_legendre(int n, double *nodes, double *weights);

#endif

/*
 * Gauss-Legendre quadrature (numpy.polynomial.legendre.leggauss's twin): the n nodes on
 * [-1, 1], ascending, and their weights.
 */
#ifndef MCOSIM_GAUSS_LEGENDRE_H
#define MCOSIM_GAUSS_LEGENDRE_H

/* The nodes (roots of the Legendre polynomial P_n, by Newton's method to convergence)
 * and weights 2 / ((1 - x^2) P_n'(x)^2), symmetric and scaled to sum to 2 as numpy
 * makes them. n >= 1. */
void gauss_legendre(int n, double *nodes, double *weights);

#endif

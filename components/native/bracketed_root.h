/*
 * A root of a function of one variable in a bracket where it changes sign, by Brent's
 * method (scipy.optimize.brentq's twin: the same steps, so the same iterates for the
 * same function values).
 */
#ifndef MCOSIM_BRACKETED_ROOT_H
#define MCOSIM_BRACKETED_ROOT_H

typedef double (*RootFunction)(double x, void *context);

/* A root of f in [a, b], f(a) and f(b) of opposite signs (or one of them zero): the
 * iterate x where the bracket is narrower than xtol + rtol |x|. Returns 0, -1 if f does
 * not change sign over [a, b], -2 if maxiter iterations did not converge. */
int bracketed_root(RootFunction f, void *context, double a, double b, double xtol,
                   double rtol, int maxiter, double *root);

#endif

/* Brent's method in a sign-change bracket (see bracketed_root.h). */
#include <math.h>

#include "bracketed_root.h"

int bracketed_root(RootFunction f, void *context, double a, double b, double xtol,
                   double rtol, int maxiter, double *root) {
    /* x: the best iterate, previous: the one before, far: the other end of the bracket;
     * step: the last step, before: the one before it */
    double previous = a, x = b, far = 0.0, f_previous = f(a, context), fx = f(b, context);
    double f_far = 0.0, before = 0.0, step = 0.0;
    if (f_previous == 0.0) { *root = previous; return 0; }
    if (fx == 0.0) { *root = x; return 0; }
    if (signbit(f_previous) == signbit(fx)) return -1;
    for (int i = 0; i < maxiter; i++) {
        if (f_previous != 0.0 && fx != 0.0 && signbit(f_previous) != signbit(fx)) {
            far = previous;
            f_far = f_previous;
            before = step = x - previous;
        }
        if (fabs(f_far) < fabs(fx)) {  /* the best iterate first */
            previous = x; x = far; far = previous;
            f_previous = fx; fx = f_far; f_far = f_previous;
        }
        double tolerance = (xtol + rtol * fabs(x)) / 2.0, half = (far - x) / 2.0;
        if (fx == 0.0 || fabs(half) < tolerance) { *root = x; return 0; }
        if (fabs(before) > tolerance && fabs(fx) < fabs(f_previous)) {
            double trial;
            if (previous == far) {  /* secant */
                trial = -fx * (x - previous) / (fx - f_previous);
            } else {  /* inverse quadratic through the three points */
                double d_previous = (f_previous - fx) / (previous - x);
                double d_far = (f_far - fx) / (far - x);
                trial = -fx * (f_far * d_far - f_previous * d_previous) /
                        (d_far * d_previous * (f_far - f_previous));
            }
            if (2.0 * fabs(trial) < fmin(fabs(before), 3.0 * fabs(half) - tolerance)) {
                before = step;
                step = trial;
            } else {
                before = step = half;
            }
        } else {
            before = step = half;
        }
        previous = x;
        f_previous = fx;
        x += fabs(step) > tolerance ? step : (half > 0.0 ? tolerance : -tolerance);
        fx = f(x, context);
    }
    *root = x;
    return -2;
}

/* Gauss-Legendre nodes and weights (see gauss_legendre.h). */
#include <math.h>

#include "gauss_legendre.h"

static const double PI = 3.14159265358979323846;

/* P_n(x) and P_(n-1)(x) by the three-term recurrence. */
static void legendre(int n, double x, double *value, double *previous_value) {
    double p = 1.0, previous = 0.0;
    for (int k = 1; k <= n; k++) {
        double next = ((2.0 * k - 1.0) * x * p - (k - 1.0) * previous) / k;
        previous = p;
        p = next;
    }
    *value = p;
    *previous_value = previous;
}

void gauss_legendre(int n, double *nodes, double *weights) {
    for (int i = 0; i < (n + 1) / 2; i++) {
        double x = cos(PI * (i + 0.75) / (n + 0.5)), value, previous;  /* the i-th largest */
        for (int iteration = 0; iteration < 100; iteration++) {
            legendre(n, x, &value, &previous);
            /* P_n' = n (P_(n-1) - x P_n) / (1 - x^2) */
            double dx = value * (1.0 - x) * (1.0 + x) / (n * (previous - x * value));
            x -= dx;
            if (fabs(dx) < 1e-15) break;  /* converged quadratically: this step was the last */
        }
        legendre(n, x, &value, &previous);
        /* numpy's 1 / (P_(n-1) P_n') (2 / ((1 - x^2) P_n'^2) at a root, to a factor n / 2
         * that the scaling below restores) */
        double derivative = n * (previous - x * value) / ((1.0 - x) * (1.0 + x));
        double weight = 1.0 / (previous * derivative);
        nodes[n - 1 - i] = x;
        nodes[i] = -x;
        weights[i] = weights[n - 1 - i] = weight;
    }
    if (n % 2) nodes[n / 2] = 0.0;
    double sum = 0.0;
    for (int i = 0; i < n; i++) sum += weights[i];
    for (int i = 0; i < n; i++) weights[i] *= 2.0 / sum;
}

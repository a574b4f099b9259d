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

/* The Legendre series sum_k c[k] P_k(x), count terms, by the Clenshaw recurrence as
 * numpy's legval evaluates it. */
static double series(const double *c, int count, double x) {
    if (count == 1) return c[0];
    double c0 = c[count - 2], c1 = c[count - 1];
    for (int i = 3, nd = count; i <= count; i++) {
        double t = c0;
        nd--;
        c0 = c[count - i] - c1 * ((nd - 1.0) / nd);
        c1 = t + c1 * x * ((2.0 * nd - 1.0) / nd);
    }
    return c0 + c1 * x;
}

/* numpy's pairwise sum of n <= 128 doubles (in one block: eight partial sums). */
static double pairwise_sum(const double *a, int n) {
    if (n < 8) {
        double s = 0.0;
        for (int i = 0; i < n; i++) s += a[i];
        return s;
    }
    double r[8];
    int i;
    for (int j = 0; j < 8; j++) r[j] = a[j];
    for (i = 8; i < n - n % 8; i += 8)
        for (int j = 0; j < 8; j++) r[j] += a[i + j];
    double s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; i++) s += a[i];
    return s;
}

void gauss_legendre(int n, double *nodes, double *weights) {
    double c[GAUSS_LEGENDRE_MAX + 1] = {0.0}, derivative[GAUSS_LEGENDRE_MAX] = {0.0};
    double fm[GAUSS_LEGENDRE_MAX], df[GAUSS_LEGENDRE_MAX], x[GAUSS_LEGENDRE_MAX];
    c[n] = 1.0;                                       /* P_n */
    for (int k = n - 1; k >= 0; k -= 2) derivative[k] = 2.0 * k + 1.0;  /* numpy's legder */
    double largest_fm = 0.0, largest_df = 0.0;
    for (int i = 0; i < n; i++) {
        /* the i-th smallest root, by Newton's method to convergence */
        double root = -cos(PI * (i + 0.75) / (n + 0.5)), value, previous;
        for (int iteration = 0; iteration < 100; iteration++) {
            legendre(n, root, &value, &previous);
            /* P_n' = n (P_(n-1) - x P_n) / (1 - x^2) */
            double dx = value * (1.0 - root) * (1.0 + root) / (n * (previous - root * value));
            root -= dx;
            if (fabs(dx) < 1e-15) break;  /* converged quadratically: this step was the last */
        }
        /* then as numpy: one Newton step on the series, P_n' taken before it, P_(n-1)
         * after it, the weights 1 / (P_(n-1) P_n') scaled below */
        df[i] = series(derivative, n, root);
        x[i] = root - series(c, n + 1, root) / df[i];
        fm[i] = series(c + 1, n, x[i]);
        largest_fm = fmax(largest_fm, fabs(fm[i]));
        largest_df = fmax(largest_df, fabs(df[i]));
    }
    for (int i = 0; i < n; i++) weights[i] = 1.0 / ((fm[i] / largest_fm) * (df[i] / largest_df));
    for (int i = 0; i < n / 2; i++) {  /* symmetric */
        double w = (weights[i] + weights[n - 1 - i]) / 2.0;
        weights[i] = weights[n - 1 - i] = w;
    }
    for (int i = 0; i < n; i++) nodes[i] = (x[i] - x[n - 1 - i]) / 2.0;
    double scale = 2.0 / pairwise_sum(weights, n);
    for (int i = 0; i < n; i++) weights[i] *= scale;
}

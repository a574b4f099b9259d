/* Small dense linear algebra (see dense.h). */
#include <math.h>
#include <stddef.h>

#include "dense.h"

/* The LU factorisation with partial pivoting of a, in place: L below the diagonal (its
 * rows interchanged with a's), U on and above; pivots[k] the row interchanged with row k
 * at step k; *swaps counts the interchanges. -1 at an exactly zero pivot. */
static int eliminate(int n, double *a, int *pivots, int *swaps) {
    *swaps = 0;
    for (int k = 0; k < n; k++) {
        int pivot = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(a[i * n + k]) > fabs(a[pivot * n + k])) pivot = i;
        if (a[pivot * n + k] == 0.0) return -1;
        pivots[k] = pivot;
        if (pivot != k) {
            for (int j = 0; j < n; j++) {
                double t = a[k * n + j];
                a[k * n + j] = a[pivot * n + j];
                a[pivot * n + j] = t;
            }
            ++*swaps;
        }
        for (int i = k + 1; i < n; i++) {
            double factor = a[i * n + k] / a[k * n + k];
            a[i * n + k] = factor;
            for (int j = k + 1; j < n; j++) a[i * n + j] -= factor * a[k * n + j];
        }
    }
    return 0;
}

int dense_factor(int n, double *a, int *pivots) {
    int swaps;
    return n < 1 || n > DENSE_MAX || eliminate(n, a, pivots, &swaps) != 0 ? -1 : 0;
}

void dense_solve_factored(int n, const double *lu, const int *pivots, double *b) {
    for (int k = 0; k < n; k++) {  /* the interchanges, in their order (LAPACK dlaswp) */
        double t = b[k];
        b[k] = b[pivots[k]];
        b[pivots[k]] = t;
    }
    for (int k = 0; k < n; k++)  /* L y = P b, column by column */
        for (int i = k + 1; i < n; i++) b[i] -= lu[i * n + k] * b[k];
    for (int i = n - 1; i >= 0; i--) {  /* U x = y */
        double sum = b[i];
        for (int j = i + 1; j < n; j++) sum -= lu[i * n + j] * b[j];
        b[i] = sum / lu[i * n + i];
    }
}

int dense_solve(int n, double *a, double *b) {
    int pivots[DENSE_MAX];
    if (dense_factor(n, a, pivots) != 0) return -1;
    dense_solve_factored(n, a, pivots, b);
    return 0;
}

double dense_determinant(int n, double *a) {
    int swaps, pivots[DENSE_MAX];
    if (n < 1 || n > DENSE_MAX || eliminate(n, a, pivots, &swaps) != 0) return 0.0;
    double sign = swaps % 2 ? -1.0 : 1.0, logarithm = 0.0;
    for (int i = 0; i < n; i++) {
        double u = a[i * n + i];
        if (u < 0.0) sign = -sign;
        logarithm += log(fabs(u));
    }
    return sign * exp(logarithm);
}

void dense_multiply(int rows, int columns, const double *a, const double *x, double *y) {
    for (int i = 0; i < rows; i++) {
        double sum = 0.0;
        for (int j = 0; j < columns; j++) sum += a[i * columns + j] * x[j];
        y[i] = sum;
    }
}

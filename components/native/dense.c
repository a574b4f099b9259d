/* Small dense linear algebra (see dense.h). */
#include <math.h>
#include <stddef.h>

#include "dense.h"

/* LU factorisation with partial pivoting in place (LAPACK dgetrf's pivots: the row of
 * the largest |a| in the column, the first of equals), the row swaps applied to b too
 * (if given); the number of swaps, or -1 for an exactly singular a. */
static int factor(int n, double *a, double *b) {
    int swaps = 0;
    for (int k = 0; k < n; k++) {
        int pivot = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(a[i * n + k]) > fabs(a[pivot * n + k])) pivot = i;
        if (a[pivot * n + k] == 0.0) return -1;
        if (pivot != k) {
            for (int j = 0; j < n; j++) {
                double t = a[k * n + j];
                a[k * n + j] = a[pivot * n + j];
                a[pivot * n + j] = t;
            }
            if (b != NULL) {
                double t = b[k];
                b[k] = b[pivot];
                b[pivot] = t;
            }
            swaps++;
        }
        for (int i = k + 1; i < n; i++) {
            double factor = a[i * n + k] / a[k * n + k];
            a[i * n + k] = factor;
            for (int j = k + 1; j < n; j++) a[i * n + j] -= factor * a[k * n + j];
            if (b != NULL) b[i] -= factor * b[k];
        }
    }
    return swaps;
}

int dense_solve(int n, double *a, double *b) {
    if (n < 1 || n > DENSE_MAX || factor(n, a, b) < 0) return -1;
    for (int i = n - 1; i >= 0; i--) {
        double sum = b[i];
        for (int j = i + 1; j < n; j++) sum -= a[i * n + j] * b[j];
        b[i] = sum / a[i * n + i];
    }
    return 0;
}

double dense_determinant(int n, double *a) {
    int swaps = factor(n, a, NULL);
    if (swaps < 0) return 0.0;
    double sign = swaps % 2 ? -1.0 : 1.0, logarithm = 0.0;
    for (int i = 0; i < n; i++) {
        if (a[i * n + i] < 0.0) sign = -sign;
        logarithm += log(fabs(a[i * n + i]));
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

/* Singular values of a small square matrix (see singular_values.h, jacobi_svd.h). */
#include <math.h>
#include <stddef.h>

#include "jacobi_svd.h"
#include "singular_values.h"

int singular_values(int n, const double *a, double *sigma) {
    if (n < 1 || n > SINGULAR_VALUES_MAX) return -1;
    double u[SINGULAR_VALUES_MAX * SINGULAR_VALUES_MAX];
    for (int i = 0; i < n * n; i++) u[i] = a[i];
    jacobi_orthogonalize(n, u, NULL);  /* the columns are then U Sigma */
    for (int j = 0; j < n; j++) {
        double sum = 0.0;
        for (int i = 0; i < n; i++) sum += u[i * n + j] * u[i * n + j];
        sigma[j] = sqrt(sum);
    }
    for (int j = 1; j < n; j++)  /* largest first */
        for (int k = j; k > 0 && sigma[k] > sigma[k - 1]; k--) {
            double t = sigma[k];
            sigma[k] = sigma[k - 1];
            sigma[k - 1] = t;
        }
    return 0;
}

double condition_number(int n, const double *a) {
    double sigma[SINGULAR_VALUES_MAX];
    if (singular_values(n, a, sigma) != 0) return NAN;
    for (int i = 0; i < n * n; i++)
        if (!isfinite(a[i])) return NAN;
    double ratio = sigma[0] / sigma[n - 1];
    return isnan(ratio) ? INFINITY : ratio;  /* numpy: the 0 / 0 of a zero matrix is inf */
}

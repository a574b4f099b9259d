/* Singular values of a small square matrix (see singular_values.h). */
#include <float.h>
#include <math.h>

#include "singular_values.h"

/* Sweeps of rotations at most: the method converges quadratically, a 3 x 3 matrix in
 * under ten. */
#define MAX_SWEEPS 60

int singular_values(int n, const double *a, double *sigma) {
    if (n < 1 || n > SINGULAR_VALUES_MAX) return -1;
    double u[SINGULAR_VALUES_MAX * SINGULAR_VALUES_MAX];
    for (int i = 0; i < n * n; i++) u[i] = a[i];
    /* rotate pairs of columns until every pair is orthogonal to working precision: the
     * columns are then U Sigma, their norms the singular values */
    for (int sweep = 0, rotated = 1; rotated && sweep < MAX_SWEEPS; sweep++) {
        rotated = 0;
        for (int p = 0; p < n - 1; p++)
            for (int q = p + 1; q < n; q++) {
                double alpha = 0.0, beta = 0.0, gamma = 0.0;
                for (int i = 0; i < n; i++) {
                    alpha += u[i * n + p] * u[i * n + p];
                    beta += u[i * n + q] * u[i * n + q];
                    gamma += u[i * n + p] * u[i * n + q];
                }
                if (gamma == 0.0 || fabs(gamma) <= DBL_EPSILON * sqrt(alpha * beta)) continue;
                rotated = 1;
                double zeta = (beta - alpha) / (2.0 * gamma);
                double t = (zeta >= 0.0 ? 1.0 : -1.0) / (fabs(zeta) + sqrt(1.0 + zeta * zeta));
                double c = 1.0 / sqrt(1.0 + t * t), s = c * t;
                for (int i = 0; i < n; i++) {
                    double up = u[i * n + p], uq = u[i * n + q];
                    u[i * n + p] = c * up - s * uq;
                    u[i * n + q] = s * up + c * uq;
                }
            }
    }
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

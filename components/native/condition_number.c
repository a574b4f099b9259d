/* The 2-norm condition number (see condition_number.h). */
#include <float.h>
#include <math.h>
#include <string.h>

#include "condition_number.h"
#include "dense.h"

/* Sweeps of the one-sided Jacobi method: it converges quadratically, in 5-10 sweeps for
 * the matrices here. */
#define SWEEPS 60

double condition_number(int n, const double *a) {
    double u[DENSE_MAX * DENSE_MAX];
    memcpy(u, a, (size_t)(n * n) * sizeof *u);
    for (int sweep = 0; sweep < SWEEPS; sweep++) {
        int rotated = 0;
        for (int p = 0; p < n - 1; p++) {
            for (int q = p + 1; q < n; q++) {
                double alpha = 0.0, beta = 0.0, gamma = 0.0;
                for (int i = 0; i < n; i++) {
                    alpha += u[i * n + p] * u[i * n + p];
                    beta += u[i * n + q] * u[i * n + q];
                    gamma += u[i * n + p] * u[i * n + q];
                }
                if (fabs(gamma) <= DBL_EPSILON * sqrt(alpha * beta)) continue;
                rotated = 1;  /* the rotation making columns p and q orthogonal */
                double zeta = (beta - alpha) / (2.0 * gamma);
                double t = (zeta >= 0.0 ? 1.0 : -1.0) / (fabs(zeta) + sqrt(1.0 + zeta * zeta));
                double c = 1.0 / sqrt(1.0 + t * t), s = c * t;
                for (int i = 0; i < n; i++) {
                    double x = u[i * n + p], y = u[i * n + q];
                    u[i * n + p] = c * x - s * y;
                    u[i * n + q] = s * x + c * y;
                }
            }
        }
        if (!rotated) break;
    }
    double largest = 0.0, smallest = INFINITY;
    for (int k = 0; k < n; k++) {
        double norm = 0.0;
        for (int i = 0; i < n; i++) norm += u[i * n + k] * u[i * n + k];
        norm = sqrt(norm);
        if (norm > largest) largest = norm;
        if (norm < smallest) smallest = norm;
    }
    return largest / smallest;
}

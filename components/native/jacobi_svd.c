/* One-sided Jacobi rotations (see jacobi_svd.h). */
#include <float.h>
#include <math.h>
#include <stddef.h>

#include "jacobi_svd.h"

/* Rotate columns p and q of x (n x n) by the angle with cosine c and sine s. */
static void rotate_columns(int n, double *x, int p, int q, double c, double s) {
    for (int i = 0; i < n; i++) {
        double xp = x[i * n + p], xq = x[i * n + q];
        x[i * n + p] = c * xp - s * xq;
        x[i * n + q] = s * xp + c * xq;
    }
}

int jacobi_orthogonalize(int n, double *u, double *v) {
    for (int sweep = 0; sweep < JACOBI_SVD_SWEEPS; sweep++) {
        int rotated = 0;
        for (int p = 0; p < n - 1; p++)
            for (int q = p + 1; q < n; q++) {
                double alpha = 0.0, beta = 0.0, gamma = 0.0;
                for (int i = 0; i < n; i++) {
                    alpha += u[i * n + p] * u[i * n + p];
                    beta += u[i * n + q] * u[i * n + q];
                    gamma += u[i * n + p] * u[i * n + q];
                }
                if (gamma == 0.0 || fabs(gamma) <= DBL_EPSILON * sqrt(alpha * beta)) continue;
                rotated = 1;  /* the rotation that makes columns p and q orthogonal */
                double zeta = (beta - alpha) / (2.0 * gamma);
                double t = (zeta >= 0.0 ? 1.0 : -1.0) / (fabs(zeta) + sqrt(1.0 + zeta * zeta));
                double c = 1.0 / sqrt(1.0 + t * t), s = c * t;
                rotate_columns(n, u, p, q, c, s);
                if (v != NULL) rotate_columns(n, v, p, q, c, s);
            }
        if (!rotated) return 1;
    }
    return 0;
}

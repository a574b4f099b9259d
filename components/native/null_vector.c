/* One-sided Jacobi SVD for the null vector (see null_vector.h). */
#include <float.h>
#include <math.h>
#include <string.h>

#include "null_vector.h"

/* Rotate columns p and q of x (n x n) by the angle with cosine c and sine s. */
static void rotate_columns(int n, double *x, int p, int q, double c, double s) {
    for (int i = 0; i < n; i++) {
        double xp = x[i * n + p], xq = x[i * n + q];
        x[i * n + p] = c * xp - s * xq;
        x[i * n + q] = s * xp + c * xq;
    }
}

int null_vector(int n, const double *a, double *v) {
    if (n < 1 || n > NULL_VECTOR_MAX) return -1;
    double u[NULL_VECTOR_MAX * NULL_VECTOR_MAX], right[NULL_VECTOR_MAX * NULL_VECTOR_MAX];
    memcpy(u, a, sizeof(double) * n * n);
    for (int i = 0; i < n * n; i++) right[i] = i % (n + 1) == 0 ? 1.0 : 0.0;
    int converged = 0;
    for (int sweep = 0; sweep < 60 && !converged; sweep++) {
        converged = 1;
        for (int p = 0; p < n - 1; p++)
            for (int q = p + 1; q < n; q++) {
                double alpha = 0.0, beta = 0.0, gamma = 0.0;
                for (int i = 0; i < n; i++) {
                    alpha += u[i * n + p] * u[i * n + p];
                    beta += u[i * n + q] * u[i * n + q];
                    gamma += u[i * n + p] * u[i * n + q];
                }
                if (fabs(gamma) <= DBL_EPSILON * sqrt(alpha * beta)) continue;
                converged = 0;  /* make columns p and q orthogonal */
                double zeta = (beta - alpha) / (2.0 * gamma);
                double t = copysign(1.0, zeta) / (fabs(zeta) + sqrt(1.0 + zeta * zeta));
                double c = 1.0 / sqrt(1.0 + t * t);
                rotate_columns(n, u, p, q, c, c * t);
                rotate_columns(n, right, p, q, c, c * t);
            }
    }
    if (!converged) return -1;
    int smallest = 0;
    double least = INFINITY;
    for (int j = 0; j < n; j++) {
        double norm = 0.0;
        for (int i = 0; i < n; i++) norm += u[i * n + j] * u[i * n + j];
        if (norm < least) least = norm, smallest = j;
    }
    for (int i = 0; i < n; i++) v[i] = right[i * n + smallest];
    return 0;
}

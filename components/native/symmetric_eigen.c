/* The generalised symmetric eigenproblem by Cholesky and Jacobi (see symmetric_eigen.h). */
#include <float.h>
#include <math.h>
#include <string.h>

#include "symmetric_eigen.h"

#define MAX SYMMETRIC_EIGEN_MAX

/* Lower Cholesky factor l of b; -1 if b is not positive definite. */
static int cholesky(int n, const double *b, double *l) {
    memset(l, 0, sizeof(double) * n * n);
    for (int j = 0; j < n; j++) {
        double d = b[j * n + j];
        for (int k = 0; k < j; k++) d -= l[j * n + k] * l[j * n + k];
        if (!(d > 0.0)) return -1;
        l[j * n + j] = sqrt(d);
        for (int i = j + 1; i < n; i++) {
            double s = b[i * n + j];
            for (int k = 0; k < j; k++) s -= l[i * n + k] * l[j * n + k];
            l[i * n + j] = s / l[j * n + j];
        }
    }
    return 0;
}

/* Eigenvalues (the diagonal of a, diagonalised in place) and eigenvectors (columns of
 * v) of the symmetric a by cyclic Jacobi rotations. */
static int jacobi(int n, double *a, double *v) {
    for (int i = 0; i < n * n; i++) v[i] = i % (n + 1) == 0 ? 1.0 : 0.0;
    for (int sweep = 0; sweep < 100; sweep++) {
        int rotated = 0;
        for (int p = 0; p < n - 1; p++)
            for (int q = p + 1; q < n; q++) {
                double apq = a[p * n + q];
                if (fabs(apq) <= DBL_EPSILON * 1e-3 * sqrt(fabs(a[p * n + p] * a[q * n + q]))) {
                    a[p * n + q] = a[q * n + p] = 0.0;
                    continue;
                }
                rotated = 1;
                double theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                double t = copysign(1.0, theta) / (fabs(theta) + sqrt(theta * theta + 1.0));
                double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < n; k++) {  /* a J */
                    double akp = a[k * n + p], akq = a[k * n + q];
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for (int k = 0; k < n; k++) {  /* J^T a J */
                    double apk = a[p * n + k], aqk = a[q * n + k];
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                a[p * n + q] = a[q * n + p] = 0.0;
                for (int k = 0; k < n; k++) {  /* v J */
                    double vkp = v[k * n + p], vkq = v[k * n + q];
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        if (!rotated) return 0;
    }
    return -1;
}

int symmetric_eigen(int n, const double *a, const double *b, double *w, double *x) {
    double l[MAX * MAX], c[MAX * MAX], y[MAX * MAX];
    if (n < 1 || n > MAX || cholesky(n, b, l) != 0) return -1;
    /* c = L^-1 a L^-T: forward substitution on the columns, then on the rows */
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            double s = a[i * n + j];
            for (int k = 0; k < i; k++) s -= l[i * n + k] * c[k * n + j];
            c[i * n + j] = s / l[i * n + i];
        }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double s = c[i * n + j];
            for (int k = 0; k < j; k++) s -= l[j * n + k] * c[i * n + k];
            c[i * n + j] = s / l[j * n + j];
        }
    for (int i = 0; i < n; i++)  /* symmetric to round-off: make it exactly so */
        for (int j = 0; j < i; j++) c[i * n + j] = c[j * n + i] = 0.5 * (c[i * n + j] + c[j * n + i]);
    if (jacobi(n, c, y) != 0) return -1;
    int order[MAX];
    for (int i = 0; i < n; i++) order[i] = i;
    for (int i = 1; i < n; i++)  /* ascending eigenvalues */
        for (int k = i; k > 0 && c[order[k] * (n + 1)] < c[order[k - 1] * (n + 1)]; k--) {
            int t = order[k];
            order[k] = order[k - 1];
            order[k - 1] = t;
        }
    for (int e = 0; e < n; e++) {
        int column = order[e];
        w[e] = c[column * (n + 1)];
        for (int i = n - 1; i >= 0; i--) {  /* x = L^-T y */
            double s = y[i * n + column];
            for (int k = i + 1; k < n; k++) s -= l[k * n + i] * x[k * n + e];
            x[i * n + e] = s / l[i * n + i];
        }
    }
    return 0;
}

/* The null vector by the one-sided Jacobi SVD (see null_vector.h, jacobi_svd.h). */
#include <math.h>
#include <string.h>

#include "jacobi_svd.h"
#include "null_vector.h"

int null_vector(int n, const double *a, double *v) {
    if (n < 1 || n > NULL_VECTOR_MAX) return -1;
    double u[NULL_VECTOR_MAX * NULL_VECTOR_MAX], right[NULL_VECTOR_MAX * NULL_VECTOR_MAX];
    memcpy(u, a, sizeof(double) * n * n);
    for (int i = 0; i < n * n; i++) right[i] = i % (n + 1) == 0 ? 1.0 : 0.0;
    if (!jacobi_orthogonalize(n, u, right)) return -1;
    int smallest = 0;  /* the column of U Sigma of least norm */
    double least = INFINITY;
    for (int j = 0; j < n; j++) {
        double norm = 0.0;
        for (int i = 0; i < n; i++) norm += u[i * n + j] * u[i * n + j];
        if (norm < least) least = norm, smallest = j;
    }
    for (int i = 0; i < n; i++) v[i] = right[i * n + smallest];
    return 0;
}

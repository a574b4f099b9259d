/* Scaling and squaring with a Pade approximant (see matrix_exponential.h). */
#include <math.h>
#include <string.h>

#include "dense.h"
#include "matrix_exponential.h"

#define MAX MATRIX_EXPONENTIAL_MAX

/* theta_m of Table 3.1 (m = 3, 5, 7, 9, 13): the largest ||A|| for which the degree-m
 * approximant is accurate to the unit round-off u = 2^-53. */
static const double THETA[5] = {1.495585217958292e-2, 2.539398330063230e-1,
                                9.504178996162932e-1, 2.097847961257068e0, 4.25};
/* u / |c_(2m+1)| = u (2m)! (2m+1)! / (m!)^2: the bound of the backward error's leading
 * term (the ell of eq. 5.1 compares ||c_(2m+1)| |A|^(2m+1)|| / ||A|| with u). */
static const double LEADING[5] = {1.1191048088221578e-11, 1.1167770708198077e-06,
                                  4.9826124310493469e-01, 6.5662862500000000e+05,
                                  1.2573361865339437e+19};

/* c = a b (n x n); c may not alias a or b. */
static void product(int n, const double *a, const double *b, double *c) {
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++) s += a[i * n + k] * b[k * n + j];
            c[i * n + j] = s;
        }
}

/* The 1-norm (largest column sum of |a|). */
static double norm1(int n, const double *a) {
    double largest = 0.0;
    for (int j = 0; j < n; j++) {
        double s = 0.0;
        for (int i = 0; i < n; i++) s += fabs(a[i * n + j]);
        if (s > largest) largest = s;
    }
    return largest;
}

/* w <- |A|^T w, `times` times: from w = 1, the column sums of |A|^k, whose largest is
 * the exact 1-norm of |A|^k. */
static void spin(int n, const double *absolute, double *w, int times) {
    double next[MAX];
    for (int t = 0; t < times; t++) {
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int i = 0; i < n; i++) s += absolute[i * n + j] * w[i];
            next[j] = s;
        }
        memcpy(w, next, sizeof(double) * n);
    }
}

static double largest(int n, const double *w) {
    double m = 0.0;
    for (int i = 0; i < n; i++) if (w[i] > m) m = w[i];
    return m;
}

/* ell(A, m) of eq. (5.1): the squarings the leading backward-error term asks for. */
static int ell(int n, const double *w, double norm, int k, int order) {
    int l = (int)ceil(log2(largest(n, w) / norm / LEADING[k]) / (2.0 * order));
    return l < 0 ? 0 : l;
}

/* sum_k coefficient[k] power_k + diagonal I, the powers A^2, A^4, ... given. */
static void combine(int n, int count, const double *const *powers, const double *coefficient,
                    double diagonal, double *out) {
    for (int i = 0; i < n * n; i++) {
        double s = coefficient[count - 1] * powers[count - 1][i];
        for (int k = count - 2; k >= 0; k--) s += coefficient[k] * powers[k][i];
        out[i] = s;
    }
    for (int i = 0; i < n; i++) out[i * n + i] += diagonal;
}

int matrix_exponential(int n, const double *a, double *e, int *degree, int *squarings) {
    if (n < 1 || n > MAX) return -1;
    double x[MAX * MAX], a2[MAX * MAX], a4[MAX * MAX], a6[MAX * MAX], a8[MAX * MAX];
    double absolute[MAX * MAX], w[MAX], u[MAX * MAX], v[MAX * MAX], t[MAX * MAX];
    int nn = n * n, m, s = 0;
    memcpy(x, a, sizeof(double) * nn);
    for (int i = 0; i < nn; i++) absolute[i] = fabs(a[i]);
    for (int i = 0; i < n; i++) w[i] = 1.0;
    spin(n, absolute, w, 1);
    double norm = largest(n, w);
    product(n, x, x, a2);
    product(n, a2, a2, a4);
    product(n, a4, a2, a6);
    double d4 = pow(norm1(n, a4), 0.25), d6 = pow(norm1(n, a6), 1.0 / 6.0), d8, d10;
    double eta1 = fmax(d4, d6), eta2 = 0.0;
    spin(n, absolute, w, 6);
    if (eta1 < THETA[0] && ell(n, w, norm, 0, 3) == 0) {
        m = 3;
    } else if (spin(n, absolute, w, 4), eta1 < THETA[1] && ell(n, w, norm, 1, 5) == 0) {
        m = 5;
    } else {
        product(n, a4, a4, a8);
        d8 = pow(norm1(n, a8), 0.125);
        eta2 = fmax(d6, d8);
        spin(n, absolute, w, 4);
        if (eta2 < THETA[2] && ell(n, w, norm, 2, 7) == 0) {
            m = 7;
        } else if (spin(n, absolute, w, 4), eta2 < THETA[3] && ell(n, w, norm, 3, 9) == 0) {
            m = 9;
        } else {
            m = 13;
            product(n, a6, a4, t);  /* A^10 */
            d10 = pow(norm1(n, t), 0.1);
            s = (int)ceil(log2(fmin(eta2, fmax(d8, d10)) / THETA[4]));
            s = s < 0 ? 0 : s;
            if (s != 0) {  /* the powers of 2^-s A: |A| scaled, and its 19 spins so far */
                double scale = pow(2.0, -s), scale19 = pow(2.0, -19.0 * s);
                for (int i = 0; i < nn; i++) absolute[i] *= scale;
                for (int i = 0; i < n; i++) w[i] *= scale19;
                norm *= scale;
            }
            spin(n, absolute, w, 8);
            s += ell(n, w, norm, 4, 13);
            if (s != 0) {
                double s1 = pow(2.0, -s), s2 = pow(4.0, -s), s4 = pow(16.0, -s), s6 = pow(64.0, -s);
                for (int i = 0; i < nn; i++) {
                    x[i] *= s1;
                    a2[i] *= s2;
                    a4[i] *= s4;
                    a6[i] *= s6;
                }
            }
        }
    }
    /* U (odd part) and V (even part) of the Pade approximant r_m = (V - U)^-1 (V + U) */
    const double *powers[4] = {a2, a4, a6, a8};
    if (m == 13) {
        static const double B[14] = {
            64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
            1187353796428800.0, 129060195264000.0, 10559470521600.0, 670442572800.0,
            33522128640.0, 1323241920.0, 40840800.0, 960960.0, 16380.0, 182.0, 1.0};
        double inner[MAX * MAX];
        const double odd_high[3] = {B[9], B[11], B[13]}, even_high[3] = {B[8], B[10], B[12]};
        const double odd_low[3] = {B[3], B[5], B[7]}, even_low[3] = {B[2], B[4], B[6]};
        combine(n, 3, powers, odd_high, 0.0, inner);   /* A^6 (A^6 + b11 A^4 + b9 A^2) */
        product(n, a6, inner, t);
        combine(n, 3, powers, odd_low, B[1], inner);   /* + b7 A^6 + b5 A^4 + b3 A^2 + b1 */
        for (int i = 0; i < nn; i++) inner[i] += t[i];
        product(n, x, inner, u);
        combine(n, 3, powers, even_high, 0.0, inner);
        product(n, a6, inner, t);
        combine(n, 3, powers, even_low, B[0], v);
        for (int i = 0; i < nn; i++) v[i] += t[i];
    } else {
        static const double B[4][10] = {
            {120.0, 60.0, 12.0, 1.0},
            {30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0},
            {17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0},
            {17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0, 2162160.0,
             110880.0, 3960.0, 90.0, 1.0}};
        const double *b = B[(m - 3) / 2];
        int count = (m - 1) / 2;  /* the powers A^2 .. A^(m-1) */
        double odd[4], even[4], inner[MAX * MAX];
        for (int k = 0; k < count; k++) odd[k] = b[2 * k + 3], even[k] = b[2 * k + 2];
        combine(n, count, powers, odd, b[1], inner);
        product(n, x, inner, u);
        combine(n, count, powers, even, b[0], v);
    }
    /* r_m = I + 2 (V - U)^-1 U, column by column */
    for (int j = 0; j < n; j++) {
        double lu[MAX * MAX], column[MAX];
        for (int i = 0; i < nn; i++) lu[i] = v[i] - u[i];
        for (int i = 0; i < n; i++) column[i] = u[i * n + j];
        if (dense_solve(n, lu, column) != 0) return -1;
        for (int i = 0; i < n; i++) e[i * n + j] = 2.0 * column[i] + (i == j ? 1.0 : 0.0);
    }
    for (int k = 0; k < s; k++) {
        product(n, e, e, t);
        memcpy(e, t, sizeof(double) * nn);
    }
    if (degree != NULL) *degree = m;
    if (squarings != NULL) *squarings = s;
    return 0;
}

/* math.hypot of CPython (see python_hypot.h). */
#include <float.h>
#include <math.h>

#include "python_hypot.h"

/* A double-length number hi + lo. */
typedef struct {
    double hi, lo;
} Double2;

/* x = hi + lo with each half of 26 significant bits (Veltkamp's splitting). */
static Double2 split(double x) {
    const double t = x * 134217729.0;  /* 2^27 + 1 */
    const double hi = t - (t - x);
    Double2 r = {hi, x - hi};
    return r;
}

/* x * y exactly (Dekker's product of the halves). */
static Double2 product(double x, double y) {
    const Double2 a = split(x), b = split(y);
    const double p = a.hi * b.hi, q = a.hi * b.lo + a.lo * b.hi;
    const double z = p + q;
    Double2 r = {z, p - z + q + a.lo * b.lo};
    return r;
}

/* a + b exactly, for |a| >= |b|. */
static Double2 sum(double a, double b) {
    const double x = a + b;
    Double2 r = {x, (a - x) + b};
    return r;
}

/* The norm of two finite magnitudes, largest ``max``. */
static double norm(double u, double v, double max) {
    int exponent;
    if (max == 0.0) return max;
    frexp(max, &exponent);
    if (exponent < -1023)  /* subnormals: scaled to normals first */
        return DBL_MIN * norm(u / DBL_MIN, v / DBL_MIN, max / DBL_MIN);
    const double scale = ldexp(1.0, -exponent), values[2] = {u, v};
    double total = 1.0, rounding = 0.0, carries = 0.0;
    for (int i = 0; i < 2; i++) {
        const double x = values[i] * scale;  /* lossless */
        const Double2 square = product(x, x), s = sum(total, square.hi);
        total = s.hi;
        rounding += square.lo;
        carries += s.lo;
    }
    double h = sqrt(total - 1.0 + (rounding + carries));
    const Double2 square = product(-h, h), s = sum(total, square.hi);
    total = s.hi;
    rounding += square.lo;
    carries += s.lo;
    h += (total - 1.0 + (rounding + carries)) / (2.0 * h);  /* differential correction */
    return h / scale;
}

double python_hypot(double x, double y) {
    const double u = fabs(x), v = fabs(y);
    if (isinf(u) || isinf(v)) return INFINITY;
    if (isnan(u) || isnan(v)) return NAN;
    return norm(u, v, u > v ? u : v);
}

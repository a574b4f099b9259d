/* Validation of real numbers and directions (see checks.h), the twin of components/checks.py. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "checks.h"

void checks_shown(double number, Repr repr, char *out, size_t size) {
    snprintf(out, size, "%g", number);
    if (strtod(out, NULL) != number || isnan(number)) repr(number, out, size);
}

/* checks._requirement: the "must be ..." part of the message. */
static void requirement(const Bounds *b, Repr repr, char *out, size_t size) {
    char low[64] = "", high[64] = "", bounds[160] = "";
    if (b->has_minimum) {
        if (b->minimum_text) snprintf(low, sizeof low, "%s", b->minimum_text);
        else checks_shown(b->minimum, repr, low, sizeof low);
    }
    if (b->has_maximum) {
        if (b->maximum_text) snprintf(high, sizeof high, "%s", b->maximum_text);
        else checks_shown(b->maximum, repr, high, sizeof high);
    }
    if (b->has_minimum && b->has_maximum)
        snprintf(bounds, sizeof bounds, "in %s%s, %s%s", b->strict ? "(" : "[", low, high,
                 b->strict_maximum ? ")" : "]");
    else if (b->has_minimum)
        snprintf(bounds, sizeof bounds, "%s %s", b->strict ? ">" : ">=", low);
    else if (b->has_maximum)
        snprintf(bounds, sizeof bounds, "%s %s", b->strict_maximum ? "<" : "<=", high);
    if (!b->infinite_allowed && bounds[0]) snprintf(out, size, "finite and %s", bounds);
    else if (!b->infinite_allowed) snprintf(out, size, "finite");
    else if (bounds[0]) snprintf(out, size, "%s (inf allowed)", bounds);
    else snprintf(out, size, "a number, not NaN");
}

int checks_real_number(double value, const char *label, const char *unit, const Bounds *b,
                       Repr repr, char *error, size_t size) {
    int valid = b->infinite_allowed ? !isnan(value) : isfinite(value);
    if (b->has_minimum) valid = valid && (b->strict ? value > b->minimum : value >= b->minimum);
    if (b->has_maximum)
        valid = valid && (b->strict_maximum ? value < b->maximum : value <= b->maximum);
    if (valid) return 0;
    char shown[64], must[256];
    checks_shown(value, repr, shown, sizeof shown);
    requirement(b, repr, must, sizeof must);
    snprintf(error, size, "%s = %s%s%s is out of range: must be %s", label, shown,
             unit[0] ? " " : "", unit, must);
    return -1;
}

int checks_unit_vector(int n, const double *value, double *out) {
    double squared = 0.0;
    for (int i = 0; i < n; i++) squared += value[i] * value[i];
    double norm = sqrt(squared);
    if (norm <= CHECKS_NORM_TOLERANCE) return -1;
    for (int i = 0; i < n; i++) out[i] = value[i] / norm;
    return 0;
}

void checks_list(int n, const double *values, Repr repr, char *out, size_t size) {
    size_t used = (size_t)snprintf(out, size, "[");
    for (int i = 0; i < n && used < size; i++) {
        char value[40];
        repr(values[i], value, sizeof value);
        used += (size_t)snprintf(out + used, size - used, "%s%s", i ? ", " : "", value);
    }
    if (used < size) snprintf(out + used, size - used, "]");
}

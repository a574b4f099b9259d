/* numpy's text of float arrays (see numpy_text.h): FloatingFormat of
 * numpy/core/arrayprint.py with floatmode "maxprec", precision 8, sign "-". */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "numpy_text.h"

#define PRECISION 8
#define MAX_VALUES 16

/* A finite value as "<integer part>.<fraction>" (positional) or "<digit>.<fraction>" and
 * the exponent (scientific): the fewest fractional digits that read back as the value
 * (numpy's unique), at most PRECISION (then rounded), trailing zeros trimmed (numpy's trim
 * "."); the fraction's length returned. */
typedef struct {
    char whole[400], fraction[16];
    int exponent;
} Parts;

static int split(double value, int scientific, Parts *parts) {
    char text[400];  /* %f of a double: at most 309 integer digits */
    for (int digits = 0; digits <= PRECISION; digits++) {  /* the fewest that read back */
        snprintf(text, sizeof text, scientific ? "%.*e" : "%.*f", digits, value);
        if (strtod(text, NULL) == value) break;
    }
    char *e = strchr(text, 'e');
    parts->exponent = e != NULL ? atoi(e + 1) : 0;
    if (e != NULL) *e = '\0';
    char *point = strchr(text, '.'), *fraction = point != NULL ? point + 1 : text + strlen(text);
    if (point != NULL) *point = '\0';
    memcpy(parts->whole, text, strlen(text) + 1);
    size_t length = strlen(fraction);
    while (length > 0 && fraction[length - 1] == '0') fraction[--length] = '\0';
    memcpy(parts->fraction, fraction, length + 1);
    return (int)length;
}

/* The text being written: out, its size and the characters written. */
typedef struct {
    char *out;
    size_t size, used;
} Text;

/* ``pad`` spaces (none if <= 0) and then ``word``, as far as they fit. */
static void append(Text *text, const char *word, int pad) {
    for (; pad > 0 && text->used + 1 < text->size; pad--) text->out[text->used++] = ' ';
    for (; *word != '\0' && text->used + 1 < text->size; word++) text->out[text->used++] = *word;
    if (text->size > 0) text->out[text->used] = '\0';
}

void numpy_array_str(const double *values, int count, char *out, size_t size) {
    double largest = 0.0, smallest = INFINITY;
    int finite = 0, negative_inf = 0;
    if (count > MAX_VALUES) count = MAX_VALUES;
    for (int i = 0; i < count; i++) {
        double v = fabs(values[i]);
        if (isinf(values[i]) && values[i] < 0) negative_inf = 1;
        if (!isfinite(values[i])) continue;
        finite++;
        if (v != 0.0) largest = fmax(largest, v), smallest = fmin(smallest, v);
    }
    int scientific = smallest < INFINITY &&
                     (largest >= 1e8 || smallest < 0.0001 || largest / smallest > 1000.0);
    Parts parts[MAX_VALUES];
    int pad_left = 0, pad_right = 0, precision = 0, exponent_size = 2;
    for (int i = 0; i < count; i++) {
        if (!isfinite(values[i])) continue;
        int length = split(values[i], scientific, &parts[i]);
        if (length > precision) precision = length;
        if ((int)strlen(parts[i].whole) > pad_left) pad_left = (int)strlen(parts[i].whole);
        if (scientific && abs(parts[i].exponent) >= 100) exponent_size = 3;
    }
    pad_right = scientific ? exponent_size + 2 + precision : precision;
    if (finite < count) {  /* nan, inf and -inf fit the width */
        int offset = pad_right + 1;
        if (3 - offset > pad_left) pad_left = 3 - offset;
        if (3 + negative_inf - offset > pad_left) pad_left = 3 + negative_inf - offset;
    }
    Text text = {out, size, 0};
    append(&text, "[", 0);
    for (int i = 0; i < count; i++) {
        const double v = values[i];
        if (i) append(&text, " ", 0);
        if (!isfinite(v)) {
            const char *word = isnan(v) ? "nan" : v < 0 ? "-inf" : "inf";
            append(&text, word, pad_left + pad_right + 1 - (int)strlen(word));
        } else {
            append(&text, parts[i].whole, pad_left - (int)strlen(parts[i].whole));
            append(&text, ".", 0);
            append(&text, parts[i].fraction, 0);
            if (scientific) {  /* every mantissa to the longest fraction (min_digits) */
                char exponent[16];
                for (int k = (int)strlen(parts[i].fraction); k < precision; k++)
                    append(&text, "0", 0);
                snprintf(exponent, sizeof exponent, "e%c%0*d", parts[i].exponent < 0 ? '-' : '+',
                         exponent_size, abs(parts[i].exponent) % 1000);
                append(&text, exponent, 0);
            } else {
                append(&text, "", pad_right - (int)strlen(parts[i].fraction));
            }
        }
    }
    append(&text, "]", 0);
}

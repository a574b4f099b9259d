/*
 * Validation of real numbers and directions with the messages of components/checks.py
 * (real_number, unit_vector), for the native models (issue 17: the same messages as the
 * Python build).
 */
#ifndef MCOSIM_CHECKS_H
#define MCOSIM_CHECKS_H

#include <stddef.h>

/* How a double is written as Python's repr() writes a float (the FMU passes block_repr). */
typedef void (*Repr)(double value, char *out, size_t size);

/* The bounds of real_number: a NULL text shows the bound's value. */
typedef struct {
    int has_minimum, strict, has_maximum, strict_maximum, infinite_allowed;
    double minimum, maximum;
    const char *minimum_text, *maximum_text;
} Bounds;

/* checks._shown: "%g" if that reads back exactly, else repr (all digits). */
void checks_shown(double number, Repr repr, char *out, size_t size);

/* checks.real_number: 0 if value is within the bounds (and finite unless infinities are
 * allowed; NaN never is), else -1 with "<label> = <value>[ <unit>] is out of range: must
 * be <requirement>" in error. */
int checks_real_number(double value, const char *label, const char *unit, const Bounds *bounds,
                       Repr repr, char *error, size_t size);

/* NORM_TOLERANCE: a direction (a plane normal, a line direction) must be longer. */
#define CHECKS_NORM_TOLERANCE 1e-12

/* checks.unit_vector: value (n) / |value| (numpy's norm, sqrt of the dot product) into
 * out; 0, or -1 (out not written) when |value| <= CHECKS_NORM_TOLERANCE. */
int checks_unit_vector(int n, const double *value, double *out);

/* A Python list of floats as str() writes it: "[1.0, 0.5, -2.0]" (the values' repr). */
void checks_list(int n, const double *values, Repr repr, char *out, size_t size);

#endif

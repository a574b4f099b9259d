/*
 * Text as numpy writes it, for the messages of the native models (an input vector in
 * fmus/block.py's "input x = [0.8 nan] is not finite").
 */
#ifndef MCOSIM_NUMPY_TEXT_H
#define MCOSIM_NUMPY_TEXT_H

#include <stddef.h>

/* str() of a 1-d float64 array of count values (numpy's default print options: at most 8
 * digits, positional or, for a magnitude >= 1e8, < 1e-4 or a ratio > 1e3 of the nonzero
 * finite values, scientific; every value padded to one width, nan and inf included), for
 * arrays short enough for one line. */
void numpy_array_str(const double *values, int count, char *out, size_t size);

#endif

/*
 * Port helpers the native FMUs share (fmus/native/<script>.c), over fmus/native/block.h:
 * the vector accessors of fmus/block.py (vector, set_vector, finite_input of a vector)
 * and an error the model raised in its own terms (fmus/block.py, _fail and _context).
 */
#ifndef MCOSIM_BLOCK_PORTS_H
#define MCOSIM_BLOCK_PORTS_H

#include "block.h"

/* vector(name, n): the values of name[1] .. name[n]. */
void ports_vector(const Block *block, const char *name, int n, double *out);

/* set_vector(name, values): name[1] .. name[n]. */
void ports_set_vector(Block *block, const char *name, int n, const double *values);

/* finite_input(name, n): the values of input vector ``name``; 0, or -1 reported as
 * "input <name> is not finite" (the Python build shows the vector after the name, as
 * numpy prints it). */
int ports_finite_input(Block *block, const char *name, int n, double *out);

/* The instance fails with "<message> (<context>)", the message with its class name
 * ("ValueError: ..."), as fmus/block.py reports an error that is no InvalidValue.
 * Returns -1. */
int ports_model_error(Block *block, const char *message);

#endif

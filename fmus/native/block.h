/*
 * The FMI-independent part of a native manipulator-cosim FMU: the C counterpart of
 * fmus/block.py for the models written in C (issue 17).
 *
 * A native FMU is the same FMU as its pythonfmu build: the build takes that build's
 * model description and generates from it the table of variables (<id>_variables.h:
 * name, value reference, causality, range, unit, start), so that value references,
 * ranges and start values are those of the Python build. A model provides a Model
 * (fmus/native/<script>.c): its hooks build the component from the parameters, compute
 * the outputs from the inputs (and its state) and advance the state over a step, each
 * reporting an invalid value with block_invalid() in the words of the Python build.
 *
 * fmi2_block.c implements the FMI 2.0 co-simulation interface over it: the state machine
 * of fmus/block.py (setup once before initialisation, a step only in step mode from where
 * the previous one ended, with a finite step > 0; nothing set after terminate), every
 * accessor guarding its value references, a failure permanent for the instance (the next
 * step returns fmi2Discard, as the Python build's), parameters range-checked when the
 * instance leaves initialisation mode.
 */
#ifndef MCOSIM_NATIVE_BLOCK_H
#define MCOSIM_NATIVE_BLOCK_H

#include <stddef.h>

enum Causality { PARAMETER, INPUT, OUTPUT };

typedef struct {
    const char *name;
    unsigned int reference;
    enum Causality causality;
    double start, minimum, maximum;  /* the range: -inf / inf where the XML has none */
    const char *unit;
    int integer;  /* an FMI Integer (a parameter's count or choice), its value held as a double */
} Variable;

typedef struct Block Block;

typedef struct {
    /* Create the component from the parameters; 0 or an error reported. */
    int (*build)(Block *block);
    /* Write every output for the current time, state and inputs. */
    int (*compute_outputs)(Block *block);
    /* Advance the state from t to t + h on the inputs set last (NULL: no state). */
    int (*advance)(Block *block, double t, double h);
    /* After a step and its outputs (fmus/block.py, stepped; NULL: nothing to do). */
    int (*stepped)(Block *block);
    size_t state_size;  /* bytes of the model's state, zeroed at instantiation */
    /* fmus/block.py, commits_sample: the step evaluates the sample from the inputs set
     * last if no get came after them, before advancing (the PO/PC, the force
     * controller). */
    int commits_sample;
    /* fmus/block.py, memoryless: the outputs depend on the inputs and parameters alone,
     * so a step after a get evaluates nothing. */
    int memoryless;
} Model;

struct Block {
    const Variable *variables;
    size_t count;
    double time;            /* the current communication point [s] (block.py: time) */
    double *values;         /* by position in variables */
    void *state;            /* the model's, state_size bytes */
    char *error;            /* the failure of the instance, or NULL */
    size_t error_size;
};

/* The value of variable ``name`` (its position in the table; -1 if unknown). */
int block_index(const Block *block, const char *name);
double block_value(const Block *block, const char *name);
void block_set(Block *block, const char *name, double value);

/* Report an invalid value: the instance fails with this message (printf format), which
 * the FMI layer logs with status Error. Returns -1 for ``return block_invalid(...)``. */
int block_invalid(Block *block, const char *format, ...);

/* ``value`` as Python's repr() writes a float (the messages of the Python build). */
void block_repr(double value, char *out, size_t size);

/* The context the Python build adds to an error a model raises in its own terms
 * (fmus/block.py, _context): the inputs and the parameters set away from their start
 * values, at most eight, "name = %.6g". */
void block_context(const Block *block, char *out, size_t size);

#endif

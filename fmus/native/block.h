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

/* A variable's type: real (FMI 2.0 Real, 3.0 Float64), integer (Integer, Int32: its value
 * is kept as a double, exactly) or string (String: a choice parameter, fmus/block.py's
 * choice_parameter; its value is the text, and the position of the text in ``choices``
 * once the parameters are checked). */
enum Kind { REAL, INTEGER, STRING };

/* The longest text a string parameter takes, with its terminating zero. */
#define BLOCK_TEXT_SIZE 256

typedef struct {
    const char *name;
    unsigned int reference;
    enum Causality causality;
    double start, minimum, maximum;  /* the range: -inf / inf where the XML has none */
    const char *unit;
    enum Kind kind;
    const char *const *choices;  /* STRING: the allowed texts, NULL-terminated; the start
                                  * is choices[start] */
} Variable;

typedef struct Block Block;

/* The slots of a block's table of names (a power of two): tables of more than three
 * quarters of it are searched name by name instead. */
#define BLOCK_SLOTS 256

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
    char *texts;            /* BLOCK_TEXT_SIZE bytes per variable: a STRING's text */
    void *state;            /* the model's, state_size bytes */
    char *error;            /* the failure of the instance, or NULL */
    size_t error_size;
    /* The lookup of a variable by name (block_index) and of a vector's elements by the
     * vector's name (block_vector): open-addressing hash tables of positions + 1 (0: an
     * empty slot), filled on the first lookup (indexed; zero where the instance creates
     * the block); for a vector v the position of v[1] and how many elements follow. */
    int indexed;
    unsigned short slots[BLOCK_SLOTS], vectors[BLOCK_SLOTS];
    unsigned char vector_sizes[BLOCK_SLOTS];
};

/* The value of variable ``name`` (its position in the table; -1 if unknown), found by
 * its hash (the block's table of names, made on the first lookup). */
int block_index(Block *block, const char *name);
double block_value(Block *block, const char *name);
void block_set(Block *block, const char *name, double value);

/* The inputs ``names`` (``count`` of them) into ``values``, refusing NaN and Inf as
 * fmus/block.py's finite_input does, in its words ("input x_d = nan is not finite"),
 * for the first one that is not finite. Returns 0, or -1 with the error reported. */
int block_finite_inputs(Block *block, const char *const names[], size_t count,
                        double values[]);

/* block_finite_inputs of the variables at ``positions`` (their block_index), for a model
 * that finds its ports once, when it is built. */
int block_finite_at(Block *block, const int positions[], size_t count, double values[]);

/* The vector ``name`` ("name[1]" .. "name[size]") read into ``out``, and written (found
 * by the vector's name where its elements follow each other in the table, else element
 * by element). */
void block_vector(Block *block, const char *name, int size, double *out);
void block_set_vector(Block *block, const char *name, int size, const double *values);

/* The input vector ``name`` (block_vector) into ``out``, refusing NaN and Inf as
 * fmus/block.py's finite_input of a vector does ("input x = [0.8 nan] is not finite", the
 * vector as numpy's str(), block_array_str). Returns 0, or -1 with the error reported. */
int block_finite_vector(Block *block, const char *name, int size, double *out);

/* The position in its choices of the string parameter ``name`` (valid once the
 * parameters are checked, that is in build and after), and its text. */
int block_choice(Block *block, const char *name);
const char *block_text(Block *block, const char *name);

/* fmus/block.py, check_sample_time: 0, or an error reported if the communication step h
 * differs from the parameter ``name`` (the model's sample time, ``what`` in the message). */
int block_check_sample_time(Block *block, double h, const char *name, const char *what);

/* Report an invalid value: the instance fails with this message (printf format), which
 * the FMI layer logs with status Error. Returns -1 for ``return block_invalid(...)``. */
int block_invalid(Block *block, const char *format, ...);

/* An error the model raises in its own terms (fmus/block.py, _fail and _context):
 * reported as "<message> (<block_context>)", the message with its class name
 * ("LinAlgError: Singular matrix"). Returns -1. */
int block_model_error(Block *block, const char *message);

/* A ValueError the model raises (block_model_error): reported as
 * "ValueError: <message> (<block_context>)". Returns -1. */
int block_value_error(Block *block, const char *format, ...);

/* ``value`` as Python's repr() writes a float (the messages of the Python build). */
void block_repr(double value, char *out, size_t size);

/* ``values`` (n >= 1) as numpy's str() writes a float array (the messages of
 * CosimBlock.finite_input for a vector): the default print options (precision 8, floatmode
 * "maxprec"), on one line (numpy wraps at 75 characters, which a few numbers never reach). */
void block_array_str(int n, const double *values, char *out, size_t size);

/* ``text`` as Python's repr() writes a str: in single quotes, or in double quotes if it
 * holds a single quote and no double one (other escapes: a backslash and the quote). */
void block_text_repr(const char *text, char *out, size_t size);

/* The context the Python build adds to an error a model raises in its own terms
 * (fmus/block.py, _context): the inputs and the parameters set away from their start
 * values, at most eight, "name = %.6g". */
void block_context(const Block *block, char *out, size_t size);

#endif

/*
 * One instance of a native FMU, FMI-independent: the life cycle of fmus/block.py (its
 * state machine, value-reference guards, the step's order, the failure that is permanent
 * for the instance) and the saved state. fmi2_block.c and fmi3_block.c map the FMI 2.0
 * and 3.0 calls onto it; each call returns 0, or -1 with the refusal or failure logged
 * (status Error) through the FMI layer's logger, naming the call as the Python build does
 * ("fmi2DoStep at t = 0 s", "fmi3GetFloat64").
 *
 * The model's file defines MODEL; the generated <id>_variables.h defines MODEL_VARIABLES,
 * MODEL_VARIABLE_COUNT, MODEL_GUID (the GUID or instantiation token) and
 * MODEL_TIME_REFERENCE (FMI 3.0's independent variable time, or -1).
 */
#ifndef MCOSIM_NATIVE_INSTANCE_H
#define MCOSIM_NATIVE_INSTANCE_H

#include <stddef.h>

#include "block.h"

extern const Model MODEL;
extern const Variable MODEL_VARIABLES[];
extern const size_t MODEL_VARIABLE_COUNT;
extern const char MODEL_GUID[];
extern const long MODEL_TIME_REFERENCE;

enum Mode { INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED };

/* Logs ``line`` ("<instance>: <message>") with status Error for the FMI layer. */
typedef void (*ErrorLogger)(void *host, const char *instance, const char *line);

typedef struct {
    Block block;
    char *name;
    const char *fmi;  /* "fmi2" or "fmi3": the prefix of the calls in messages */
    ErrorLogger log;
    void *host;       /* what log needs: the FMI layer's callbacks */
    enum Mode mode;
    int time_known, stale, built;
    char error[2048]; /* the failure of the instance, or "" */
} Instance;

/* A new instance with every variable at its start value; NULL if out of memory. */
Instance *instance_new(const char *name, const char *fmi, ErrorLogger log, void *host);
void instance_free(Instance *instance);
/* Back to the state after instantiation (fmi2Reset, fmi3Reset). */
void instance_reset(Instance *instance);

/* Logs "<instance>: <message>" with status Error. */
void instance_log(Instance *instance, const char *format, ...);
/* A refused call: logged, and the failure of the instance unless one came before. */
int instance_refuse(Instance *instance, const char *call, const char *reason);

/* The experiment's start time (fmi2SetupExperiment; FMI 3.0 gives it on entering
 * initialisation): allowed once, before initialisation. */
int instance_start_at(Instance *instance, const char *call, double start, const char *allowed);
int instance_enter_initialization(Instance *instance, const char *call);
/* Leaves initialisation: the parameters are checked, the model built, the outputs
 * computed; after an earlier failure the model is not run and the call is refused
 * ("refused <call> after an earlier error (<failure>)", as fmus/block.py logs it). */
int instance_exit_initialization(Instance *instance, const char *call);
int instance_terminate(Instance *instance, const char *call);

/* The variables of ``kind`` (REAL or INTEGER) ``references`` into ``values`` (real
 * outputs brought up to date first); references of no such variable read 0 and are
 * refused, all named in one message with the FMI type ``noun``. */
int instance_get(Instance *instance, const char *call, const char *noun, enum Kind kind,
                 const unsigned int references[], size_t n, double values[]);
/* instance_get of INTEGER variables into C ints (fmi2Integer, fmi3Int32). */
int instance_get_integers(Instance *instance, const char *call, const char *noun,
                          const unsigned int references[], size_t n, int values[]);
/* Sets parameters (before initialisation ends) and inputs of ``kind``. */
int instance_set(Instance *instance, const char *call, const char *noun, enum Kind kind,
                 const unsigned int references[], size_t n, const double values[]);
/* The texts of string variables (valid until the next set; "" for a reference of none,
 * refused as in instance_get), and their set. */
int instance_get_texts(Instance *instance, const char *call, const unsigned int references[],
                       size_t n, const char *values[]);
int instance_set_texts(Instance *instance, const char *call, const unsigned int references[],
                       size_t n, const char *const values[]);
/* A get or set of a type this FMU has no variables of: refused naming the first
 * reference (nothing to do when ``n`` is 0). */
int instance_no_variables(Instance *instance, const char *call, const char *noun,
                          const unsigned int references[], size_t n, int get);

/* One communication step from ``t`` by ``h`` (fmus/block.py, _step): refused in the
 * wrong state, for a step that is not finite and > 0, or from another time than where
 * the previous one ended, and after an earlier failure. */
int instance_step(Instance *instance, double t, double h);

/* Saved state: one block of instance_state_bytes() bytes, also its serialized form. The
 * FMI calls of it: the state saved into *state (allocated if NULL), restored, freed,
 * serialized into ``size`` bytes, deserialized into a new *state; each 0 or -1 with the
 * refusal logged naming ``call``. */
size_t instance_state_bytes(void);
int instance_get_state(Instance *instance, const char *call, void **state);
int instance_restore(Instance *instance, const char *call, const void *bytes);
void instance_free_state(void **state);
int instance_serialize_state(Instance *instance, const char *call, const void *state,
                             void *bytes, size_t size);
int instance_deserialize_state(Instance *instance, const char *call, const void *bytes,
                               size_t size, void **state);

#endif

/*
 * FMI 2.0 co-simulation interface of a native manipulator-cosim FMU over block.h (the C
 * counterpart of fmus/slave.py). The model's file defines MODEL, MODEL_VARIABLES,
 * MODEL_VARIABLE_COUNT and MODEL_GUID (the last two generated from the Python build's
 * model description).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "block.h"

extern const Model MODEL;
extern const Variable MODEL_VARIABLES[];
extern const size_t MODEL_VARIABLE_COUNT;
extern const char MODEL_GUID[];

enum Mode { INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED };

typedef struct {
    Block block;
    fmi2CallbackFunctions callbacks;
    char *name;
    enum Mode mode;
    int time_known, stale, built;
    char error[2048];
} Instance;

/* ------------------------------------------------------------------ block.h */
int block_index(const Block *block, const char *name) {
    for (size_t i = 0; i < block->count; i++)
        if (strcmp(block->variables[i].name, name) == 0) return (int)i;
    return -1;
}

double block_value(const Block *block, const char *name) {
    return block->values[block_index(block, name)];
}

void block_set(Block *block, const char *name, double value) {
    block->values[block_index(block, name)] = value;
}

int block_invalid(Block *block, const char *format, ...) {
    va_list arguments;
    va_start(arguments, format);
    vsnprintf(block->error, block->error_size, format, arguments);
    va_end(arguments);
    return -1;
}

void block_repr(double value, char *out, size_t size) {
    if (isnan(value)) { snprintf(out, size, "nan"); return; }
    if (isinf(value)) { snprintf(out, size, value > 0 ? "inf" : "-inf"); return; }
    if (value == floor(value) && fabs(value) < 1e16) {  /* Python: "1.0", "1e+16" */
        snprintf(out, size, "%.1f", value);
        return;
    }
    for (int digits = 1; digits <= 17; digits++) {  /* the shortest that reads back */
        snprintf(out, size, "%.*g", digits, value);
        if (strtod(out, NULL) == value) return;
    }
}

static int unusual(double value) {
    return value != 0.0 && (!isfinite(value) || fabs(value) < 1e-100 || fabs(value) > 1e100);
}

void block_context(const Block *block, char *out, size_t size) {
    int shown[64], count = 0, far = 0;
    for (size_t i = 0; i < block->count && count < 64; i++)
        if (block->variables[i].causality != OUTPUT && unusual(block->values[i]))
            shown[count++] = (int)i, far = 1;
    if (!far) {
        for (size_t i = 0; i < block->count && count < 64; i++)
            if (block->variables[i].causality == INPUT) shown[count++] = (int)i;
        for (size_t i = 0; i < block->count && count < 64; i++)
            if (block->variables[i].causality == PARAMETER &&
                    block->values[i] != block->variables[i].start)
                shown[count++] = (int)i;
    }
    if (count == 0) { snprintf(out, size, "with the default parameters"); return; }
    size_t used = (size_t)snprintf(out, size, "%s: ", far ?
        "values far outside the usual range" : "inputs and parameters set");
    for (int k = 0; k < count && k < 8 && used < size; k++)
        used += (size_t)snprintf(out + used, size - used, "%s%s = %.6g", k ? ", " : "",
                                 block->variables[shown[k]].name,
                                 block->values[shown[k]]);
    if (count > 8 && used < size) snprintf(out + used, size - used, ", ...");
}

/* ------------------------------------------------------------------ logging */
/* Log "<instance>: <message>" with status Error. The message goes formatted, as the
 * logger's message argument (hosts differ in whether they format it again; ours never
 * holds a '%'). */
static void log_error(Instance *instance, const char *format, ...) {
    char message[2300], line[2400];
    va_list arguments;
    va_start(arguments, format);
    vsnprintf(message, sizeof message, format, arguments);
    va_end(arguments);
    snprintf(line, sizeof line, "%s: %s", instance->name, message);
    if (instance->callbacks.logger != NULL)
        instance->callbacks.logger(instance->callbacks.componentEnvironment, instance->name,
                                   fmi2Error, "logStatusError", line);
}

/* A refused call: logged, and a failure of the instance unless one came before. */
static fmi2Status refuse(Instance *instance, const char *call, const char *reason) {
    if (instance->error[0] == '\0')
        snprintf(instance->error, sizeof instance->error, "%s: %s", call, reason);
    log_error(instance, "%s: %s", call, reason);
    return fmi2Error;
}

static const char *state_text(enum Mode mode);

/* A call in the wrong state (fmus/block.py, _refuse_in_state): "not allowed <state>; <allowed>". */
static fmi2Status refuse_in_state(Instance *instance, const char *call, const char *allowed) {
    char reason[320];
    snprintf(reason, sizeof reason, "not allowed %s; %s", state_text(instance->mode), allowed);
    return refuse(instance, call, reason);
}

static const char *state_text(enum Mode mode) {
    switch (mode) {
    case INSTANTIATED: return "before initialisation (the instance is instantiated)";
    case INITIALIZATION: return "in initialization mode";
    case STEPPING: return "after initialisation (the instance is in step mode)";
    default: return "after terminate";
    }
}

/* A hook's failure: the message it reported becomes the failure of the instance. */
static fmi2Status hook_failed(Instance *instance, const char *call) {
    snprintf(instance->error, sizeof instance->error, "%s: %s", call, instance->block.error);
    log_error(instance, "%s", instance->error);
    return fmi2Error;
}

/* The parameter ranges of the model description (fmus/block.py, _check_parameter_ranges). */
static int check_parameters(Instance *instance) {
    Block *block = &instance->block;
    for (size_t i = 0; i < block->count; i++) {
        const Variable *v = &block->variables[i];
        double value = block->values[i];
        if (v->causality != PARAMETER) continue;
        if (!isfinite(value) || value < v->minimum || value > v->maximum) {
            char text[64];
            if (v->integer)  /* Python's int: no ".0" */
                snprintf(text, sizeof text, "%.0f", value);
            else
                block_repr(value, text, sizeof text);
            block_invalid(block, "parameter %s = %s is out of range: allowed [%g, %g]%s%s",
                          v->name, text, v->minimum, v->maximum, v->unit[0] ? " " : "",
                          v->unit);
            return -1;
        }
    }
    return 0;
}

/* Outputs all or nothing: on a failure (or a non-finite output) the last values stay. */
static int evaluate(Instance *instance) {
    Block *block = &instance->block;
    double saved[MODEL_VARIABLE_COUNT];
    memcpy(saved, block->values, sizeof saved);
    int status = MODEL.compute_outputs(block), bad = -1, more = 0;
    for (size_t i = 0; status == 0 && i < block->count; i++)
        if (block->variables[i].causality == OUTPUT && !isfinite(block->values[i])) {
            if (bad < 0) bad = (int)i; else more++;
        }
    if (bad >= 0) {  /* as Python writes it: "nan", never "-nan"; the others counted */
        char value[16], others[48] = "", context[1024];
        block_repr(block->values[bad], value, sizeof value);
        if (more > 0) snprintf(others, sizeof others, " (and %d more)", more);
        block_context(block, context, sizeof context);
        status = block_invalid(block, "output %s = %s is not finite%s (%s)",
                               block->variables[bad].name, value, others, context);
    }
    if (status != 0) {
        for (size_t i = 0; i < block->count; i++)
            if (block->variables[i].causality == OUTPUT) block->values[i] = saved[i];
        return -1;
    }
    instance->stale = 0;
    return 0;
}

static int refresh(Instance *instance) {
    if (!instance->built) {
        if (check_parameters(instance) != 0 || MODEL.build(&instance->block) != 0) return -1;
        instance->built = 1;
    }
    return evaluate(instance);
}

/* ------------------------------------------------------------------ life cycle */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                               const fmi2String categories[]) {
    (void)c; (void)on; (void)n; (void)categories;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String resources, const fmi2CallbackFunctions *callbacks,
                              fmi2Boolean visible, fmi2Boolean logging) {
    (void)resources; (void)visible; (void)logging;
    if (callbacks == NULL || name == NULL) return NULL;
    const char *why = type != fmi2CoSimulation ? "this FMU supports co-simulation only" :
        (guid == NULL || strcmp(guid, MODEL_GUID) != 0) ?
        "the GUID is not this FMU's (its model description's guid)" : NULL;
    if (why != NULL) {
        char line[512];
        snprintf(line, sizeof line, "%s: fmi2Instantiate: %s", name, why);
        if (callbacks->logger != NULL)
            callbacks->logger(callbacks->componentEnvironment, name, fmi2Error,
                              "logStatusError", line);
        return NULL;
    }
    Instance *instance = calloc(1, sizeof *instance);
    double *values = calloc(MODEL_VARIABLE_COUNT, sizeof *values);
    void *state = calloc(1, MODEL.state_size ? MODEL.state_size : 1);
    char *error = calloc(1, 1024);
    char *copy = malloc(strlen(name) + 1);
    if (!instance || !values || !state || !error || !copy) {
        free(instance); free(values); free(state); free(error); free(copy);
        return NULL;
    }
    strcpy(copy, name);
    instance->name = copy;
    instance->callbacks = *callbacks;
    instance->block = (Block){.variables = MODEL_VARIABLES, .count = MODEL_VARIABLE_COUNT,
                              .values = values, .state = state, .error = error,
                              .error_size = 1024};
    for (size_t i = 0; i < MODEL_VARIABLE_COUNT; i++) values[i] = MODEL_VARIABLES[i].start;
    instance->stale = 1;
    return instance;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *instance = c;
    if (instance == NULL) return;
    free(instance->block.values);
    free(instance->block.state);
    free(instance->block.error);
    free(instance->name);
    free(instance);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined,
                               fmi2Real tolerance, fmi2Real start, fmi2Boolean stop_defined,
                               fmi2Real stop) {
    Instance *instance = c;
    (void)tolerance_defined; (void)tolerance; (void)stop_defined; (void)stop;
    if (instance->mode != INSTANTIATED)
        return refuse_in_state(instance, "fmi2SetupExperiment",
                               "it is allowed once, before fmi2EnterInitializationMode");
    if (!isfinite(start)) return refuse(instance, "fmi2SetupExperiment",
                                        "the start time is not finite");
    instance->block.time = start;
    instance->time_known = 1;
    return fmi2OK;
}

/* A life-cycle call: to mode ``to`` if ``allowed_now``, else refused in its state. */
static fmi2Status transition(Instance *instance, const char *call, int allowed_now,
                             enum Mode to, const char *allowed) {
    if (!allowed_now) return refuse_in_state(instance, call, allowed);
    instance->mode = to;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Instance *instance = c;
    return transition(instance, "fmi2EnterInitializationMode", instance->mode == INSTANTIATED,
                      INITIALIZATION, "it is allowed once, after instantiation");
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *instance = c;
    const char *call = "fmi2ExitInitializationMode";
    if (transition(instance, call, instance->mode == INITIALIZATION, STEPPING,
                   "it is allowed once, after fmi2EnterInitializationMode") != fmi2OK)
        return fmi2Error;
    if (instance->error[0] == '\0' && refresh(instance) != 0) return hook_failed(instance, call);
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Instance *instance = c;
    return transition(instance, "fmi2Terminate",
                      instance->mode == INITIALIZATION || instance->mode == STEPPING, TERMINATED,
                      "it is allowed once, after fmi2EnterInitializationMode");
}

fmi2Status fmi2Reset(fmi2Component c) {
    Instance *instance = c;
    for (size_t i = 0; i < MODEL_VARIABLE_COUNT; i++)
        instance->block.values[i] = MODEL_VARIABLES[i].start;
    memset(instance->block.state, 0, MODEL.state_size ? MODEL.state_size : 1);
    instance->mode = INSTANTIATED;
    instance->error[0] = '\0';
    instance->block.time = 0.0;
    instance->time_known = instance->built = 0;
    instance->stale = 1;
    return fmi2OK;
}

/* ------------------------------------------------------------------ values */
/* The position of the variable ``reference`` of the type (Integer or Real); -1 if none. */
static int position(fmi2ValueReference reference, int integer) {
    for (size_t i = 0; i < MODEL_VARIABLE_COUNT; i++)
        if (MODEL_VARIABLES[i].reference == reference && MODEL_VARIABLES[i].integer == integer)
            return (int)i;
    return -1;
}

/* fmi2GetReal and fmi2GetInteger: the values, the real outputs brought up to date. */
static fmi2Status get_values(Instance *instance, const fmi2ValueReference vr[], size_t n,
                             int integer, double *real, fmi2Integer *whole) {
    const char *call = integer ? "fmi2GetInteger" : "fmi2GetReal";
    if (!integer && instance->stale && instance->mode != INSTANTIATED &&
            instance->error[0] == '\0' && refresh(instance) != 0)
        return hook_failed(instance, call);
    for (size_t k = 0; k < n; k++) {
        int i = position(vr[k], integer);
        double v = i < 0 ? 0.0 : instance->block.values[i];
        if (integer) whole[k] = (fmi2Integer)v; else real[k] = v;
        if (i < 0) {
            char reason[128];
            snprintf(reason, sizeof reason, "value reference(s) [%u] are not %s variables "
                     "of this FMU", vr[k], integer ? "Integer" : "real");
            return refuse(instance, call, reason);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       fmi2Real value[]) {
    return get_values(c, vr, n, 0, value, NULL);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer value[]) {
    return get_values(c, vr, n, 1, NULL, value);
}

/* fmi2SetReal and fmi2SetInteger: parameters before initialisation, inputs until
 * terminate. */
static fmi2Status set_values(Instance *instance, const fmi2ValueReference vr[], size_t n,
                             int integer, const double *real, const fmi2Integer *whole) {
    const char *call = integer ? "fmi2SetInteger" : "fmi2SetReal";
    if (instance->mode == TERMINATED)
        return refuse(instance, call, "not allowed after terminate; a value can be set only "
                      "before terminate");
    for (size_t k = 0; k < n; k++) {
        int i = position(vr[k], integer);
        char reason[160];
        if (i < 0 || MODEL_VARIABLES[i].causality == OUTPUT) {
            snprintf(reason, sizeof reason, "value reference %u is no %s parameter or input "
                     "of this FMU", vr[k], integer ? "Integer" : "real");
            return refuse(instance, call, reason);
        }
        if (MODEL_VARIABLES[i].causality == PARAMETER && instance->mode == STEPPING) {
            snprintf(reason, sizeof reason, "parameter %s is fixed: it cannot change after "
                     "initialisation", MODEL_VARIABLES[i].name);
            char fixed[160];
            snprintf(fixed, sizeof fixed, "fmi2Set(%s)", MODEL_VARIABLES[i].name);
            return refuse(instance, fixed, reason);
        }
        instance->block.values[i] = integer ? (double)whole[k] : real[k];
        if (MODEL_VARIABLES[i].causality == PARAMETER) instance->built = 0;
        instance->stale = 1;
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real value[]) {
    return set_values(c, vr, n, 0, value, NULL);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer value[]) {
    return set_values(c, vr, n, 1, NULL, value);
}

/* This FMU has only Real and Integer variables: every other accessor refuses its
 * references. */
#define NO_VARIABLES_OF(TYPE, CTYPE)                                                       \
    fmi2Status fmi2Get##TYPE(fmi2Component c, const fmi2ValueReference vr[], size_t n,    \
                             CTYPE value[]) {                                             \
        (void)value;                                                                      \
        if (n == 0) return fmi2OK;                                                        \
        char reason[128];                                                                 \
        snprintf(reason, sizeof reason, "value reference(s) [%u] are not " #TYPE          \
                 " variables of this FMU", vr[0]);                                        \
        return refuse(c, "fmi2Get" #TYPE, reason);                                        \
    }                                                                                     \
    fmi2Status fmi2Set##TYPE(fmi2Component c, const fmi2ValueReference vr[], size_t n,    \
                             const CTYPE value[]) {                                       \
        (void)value;                                                                      \
        if (n == 0) return fmi2OK;                                                        \
        char reason[128];                                                                 \
        snprintf(reason, sizeof reason, "value reference %u is no " #TYPE " parameter or " \
                 "input of this FMU", vr[0]);                                             \
        return refuse(c, "fmi2Set" #TYPE, reason);                                        \
    }
NO_VARIABLES_OF(Boolean, fmi2Boolean)
NO_VARIABLES_OF(String, fmi2String)

/* ------------------------------------------------------------------ step */
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_rollback) {
    Instance *instance = c;
    char call[64], reason[512];
    (void)no_rollback;
    snprintf(call, sizeof call, "fmi2DoStep at t = %.9g s", t);
    if (instance->error[0] != '\0') {
        log_error(instance, "refused %s after an earlier error (%s)", call, instance->error);
        return fmi2Discard;
    }
    if (instance->mode != STEPPING) {
        snprintf(reason, sizeof reason, "not allowed %s; a step is allowed after "
                 "fmi2ExitInitializationMode and before fmi2Terminate",
                 state_text(instance->mode));
    } else if (!(isfinite(h) && h > 0.0)) {
        snprintf(reason, sizeof reason, "the communication step size %g s is not finite and "
                 "> 0", h);
    } else if (!isfinite(t)) {
        snprintf(reason, sizeof reason, "the current communication point %g s is not "
                 "finite", t);
    } else if (instance->time_known && fabs(t - instance->block.time) >
               1e-9 * fmax(fmax(fabs(t), fabs(instance->block.time)), h)) {
        snprintf(reason, sizeof reason, "the current communication point t = %.17g s is not "
                 "where the previous step ended (%.17g s): FMI requires the previous point "
                 "plus the step size, and this FMU cannot go back or skip ahead", t,
                 instance->block.time);
    } else {
        reason[0] = '\0';
    }
    if (reason[0] != '\0') {
        refuse(instance, call, reason);
        return fmi2Discard;
    }
    /* the order of fmus/block.py, _step */
    if ((!instance->built || (MODEL.commits_sample && instance->stale))
            && refresh(instance) != 0) {
        hook_failed(instance, call);
        return fmi2Discard;
    }
    if (MODEL.advance != NULL && MODEL.advance(&instance->block, t, h) != 0) {
        hook_failed(instance, call);
        return fmi2Discard;
    }
    instance->block.time = t + h;
    instance->time_known = 1;
    if (!(MODEL.memoryless && !instance->stale) && evaluate(instance) != 0) {
        hook_failed(instance, call);
        return fmi2Discard;
    }
    if (MODEL.stepped != NULL && MODEL.stepped(&instance->block) != 0) {
        hook_failed(instance, call);
        return fmi2Discard;
    }
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    return refuse(c, "fmi2CancelStep", "this FMU never returns fmi2Pending");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return refuse(c, "fmi2GetStatus", "not supported (no asynchronous steps)");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    Instance *instance = c;
    if (s != fmi2LastSuccessfulTime)
        return refuse(instance, "fmi2GetRealStatus", "only fmi2LastSuccessfulTime is known");
    *value = instance->block.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) {
    (void)s; (void)v;
    return refuse(c, "fmi2GetIntegerStatus", "not supported");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    (void)s; (void)v;
    return refuse(c, "fmi2GetBooleanStatus", "not supported");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) {
    (void)s; (void)v;
    return refuse(c, "fmi2GetStringStatus", "not supported");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t n, const fmi2Integer order[],
                                       const fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value;
    return refuse(c, "fmi2SetRealInputDerivatives", "canInterpolateInputs is false");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t n, const fmi2Integer order[],
                                        fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value;
    return refuse(c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder is 0");
}

/* ------------------------------------------------------------------ saved state */
/* A saved state: everything that defines the instance's future (fmus/block.py: values,
 * the model's state, the time, the mode, the failure, the stale and built flags), as one
 * block of bytes that is also its serialized form, after a header naming the GUID and
 * the sizes (a state of another FMU or build is refused at the set). */
typedef struct {
    char magic[16];  /* "mcosim-state-1" */
    char guid[64];
    size_t values, state;  /* counts: doubles, bytes */
    enum Mode mode;
    double time;
    int time_known, stale, built;
    char error[2048];
} StateHeader;

static size_t state_bytes(void) {
    return sizeof(StateHeader) + MODEL_VARIABLE_COUNT * sizeof(double) + MODEL.state_size;
}

static void header_of(StateHeader *header) {
    memset(header, 0, sizeof *header);
    strcpy(header->magic, "mcosim-state-1");
    snprintf(header->guid, sizeof header->guid, "%s", MODEL_GUID);
    header->values = MODEL_VARIABLE_COUNT;
    header->state = MODEL.state_size;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Instance *instance = c;
    unsigned char *bytes = *state != NULL ? *state : malloc(state_bytes());
    if (bytes == NULL) return refuse(instance, "fmi2GetFMUstate", "out of memory");
    StateHeader header;
    header_of(&header);
    header.mode = instance->mode;
    header.time = instance->block.time;
    header.time_known = instance->time_known;
    header.stale = instance->stale;
    header.built = instance->built;
    memcpy(header.error, instance->error, sizeof header.error);
    memcpy(bytes, &header, sizeof header);
    memcpy(bytes + sizeof header, instance->block.values, MODEL_VARIABLE_COUNT * sizeof(double));
    memcpy(bytes + sizeof header + MODEL_VARIABLE_COUNT * sizeof(double), instance->block.state,
           MODEL.state_size);
    *state = bytes;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    Instance *instance = c;
    StateHeader header, expected;
    if (state == NULL) return refuse(instance, "fmi2SetFMUstate", "refused: no state given");
    memcpy(&header, state, sizeof header);
    header_of(&expected);
    if (memcmp(header.magic, expected.magic, sizeof header.magic) != 0 ||
            strcmp(header.guid, expected.guid) != 0 || header.values != expected.values ||
            header.state != expected.state)
        return refuse(instance, "fmi2SetFMUstate", "refused: the state is of another FMU or "
                      "build");
    const unsigned char *bytes = state;
    memcpy(instance->block.values, bytes + sizeof header, MODEL_VARIABLE_COUNT * sizeof(double));
    memcpy(instance->block.state, bytes + sizeof header + MODEL_VARIABLE_COUNT * sizeof(double),
           MODEL.state_size);
    instance->mode = header.mode;
    instance->block.time = header.time;
    instance->time_known = header.time_known;
    instance->stale = header.stale;
    instance->built = header.built;
    memcpy(instance->error, header.error, sizeof instance->error);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    (void)c;
    if (state != NULL) {
        free(*state);
        *state = NULL;
    }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    (void)c; (void)state;
    *size = state_bytes();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[],
                                 size_t size) {
    if (size < state_bytes()) return refuse(c, "fmi2SerializeFMUstate", "the buffer is too small");
    memcpy(bytes, state, state_bytes());
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                   fmi2FMUstate *state) {
    if (size != state_bytes())
        return refuse(c, "fmi2DeSerializeFMUstate", "the bytes are no state of this FMU");
    unsigned char *copy = malloc(size);
    if (copy == NULL) return refuse(c, "fmi2DeSerializeFMUstate", "out of memory");
    memcpy(copy, bytes, size);
    *state = copy;  /* a new state: *state holds nothing of ours on entry */
    return fmi2OK;
}

/* ------------------------------------------------------------------ not supported */
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[],
                                        size_t nu, const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real du[], fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)du; (void)dz;
    return refuse(c, "fmi2GetDirectionalDerivative", "providesDirectionalDerivative is false");
}

/*
 * FMI 3.0 co-simulation interface of a native manipulator-cosim FMU (the C counterpart
 * of fmus/slave3.py): each call mapped onto instance.h. Every refused or failed call
 * returns fmi3Error with its reason logged, a step too (as the Python build's); model
 * exchange, scheduled execution, clocks and the event functions are refused.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "instance.h"

typedef struct {
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log;
} Host;

typedef struct {
    Host host;
    Instance *core;
} Fmi3Instance;

static void log_line(void *host, const char *instance, const char *line) {
    const Host *h = host;
    (void)instance;
    if (h->log != NULL) h->log(h->environment, fmi3Error, "logStatusError", line);
}

static Instance *core(fmi3Instance c) { return ((Fmi3Instance *)c)->core; }

static fmi3Status status(int result) { return result == 0 ? fmi3OK : fmi3Error; }

static fmi3Status refuse(fmi3Instance c, const char *call, const char *reason) {
    return status(instance_refuse(core(c), call, reason));
}

/* ------------------------------------------------------------------ life cycle */
const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n,
                               const fmi3String categories[]) {
    (void)c; (void)on; (void)n; (void)categories;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(
        fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
        fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_return,
        const fmi3ValueReference intermediate[], size_t n_intermediate,
        fmi3InstanceEnvironment environment, fmi3LogMessageCallback log,
        fmi3IntermediateUpdateCallback update) {
    (void)resources; (void)visible; (void)logging; (void)intermediate; (void)n_intermediate;
    (void)update;
    if (name == NULL) return NULL;
    Host host = {environment, log};
    const char *why = (token == NULL || strcmp(token, MODEL_GUID) != 0) ?
        "the instantiation token is not this FMU's (its model description's)" :
        event_mode ? "eventModeUsed: this FMU has no event mode" :
        early_return ? "earlyReturnAllowed: this FMU never returns early" : NULL;
    if (why != NULL) {
        char line[512];
        snprintf(line, sizeof line, "%s: fmi3InstantiateCoSimulation: %s", name, why);
        log_line(&host, name, line);
        return NULL;
    }
    Fmi3Instance *instance = calloc(1, sizeof *instance);
    if (instance == NULL) return NULL;
    instance->host = host;
    instance->core = instance_new(name, "fmi3", log_line, &instance->host);
    if (instance->core == NULL) {
        free(instance);
        return NULL;
    }
    return instance;
}

/* The other interface types: no instance, the reason logged. */
static fmi3Instance no_instance(fmi3String name, fmi3InstanceEnvironment environment,
                                fmi3LogMessageCallback log, const char *call) {
    Host host = {environment, log};
    char line[512];
    snprintf(line, sizeof line, "%s: %s: this FMU supports co-simulation only",
             name ? name : "", call);
    log_line(&host, name, line);
    return NULL;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token,
                                          fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging,
                                          fmi3InstanceEnvironment environment,
                                          fmi3LogMessageCallback log) {
    (void)token; (void)resources; (void)visible; (void)logging;
    return no_instance(name, environment, log, "fmi3InstantiateModelExchange");
}

fmi3Instance fmi3InstantiateScheduledExecution(
        fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
        fmi3Boolean logging, fmi3InstanceEnvironment environment, fmi3LogMessageCallback log,
        fmi3ClockUpdateCallback clock, fmi3LockPreemptionCallback lock,
        fmi3UnlockPreemptionCallback unlock) {
    (void)token; (void)resources; (void)visible; (void)logging; (void)clock; (void)lock;
    (void)unlock;
    return no_instance(name, environment, log, "fmi3InstantiateScheduledExecution");
}

void fmi3FreeInstance(fmi3Instance c) {
    if (c == NULL) return;
    instance_free(core(c));
    free(c);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolerance_defined,
                                       fmi3Float64 tolerance, fmi3Float64 start,
                                       fmi3Boolean stop_defined, fmi3Float64 stop) {
    const char *call = "fmi3EnterInitializationMode";
    (void)tolerance_defined; (void)tolerance; (void)stop_defined; (void)stop;
    if (core(c)->mode == INSTANTIATED &&
            instance_start_at(core(c), call, start, "") != 0)
        return fmi3Error;
    return status(instance_enter_initialization(core(c), call));
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    return status(instance_exit_initialization(core(c), "fmi3ExitInitializationMode"));
}

fmi3Status fmi3Terminate(fmi3Instance c) {
    return status(instance_terminate(core(c), "fmi3Terminate"));
}

fmi3Status fmi3Reset(fmi3Instance c) {
    instance_reset(core(c));
    return fmi3OK;
}

/* ------------------------------------------------------------------ values */
fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          fmi3Float64 values[], size_t n_values) {
    if (n_values != n) return refuse(c, "fmi3GetFloat64", "nValues is not nValueReferences "
                                     "(this FMU has no arrays)");
    return status(instance_get(core(c), "fmi3GetFloat64", "real", REAL, vr, n, values));
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          const fmi3Float64 values[], size_t n_values) {
    if (n_values != n) return refuse(c, "fmi3SetFloat64", "nValues is not nValueReferences "
                                     "(this FMU has no arrays)");
    return status(instance_set(core(c), "fmi3SetFloat64", "real", REAL, vr, n, values));
}

fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                        fmi3Int32 values[], size_t n_values) {
    if (n_values != n) return refuse(c, "fmi3GetInt32", "nValues is not nValueReferences "
                                     "(this FMU has no arrays)");
    return status(instance_get_integers(core(c), "fmi3GetInt32", "Int32", vr, n, values));
}

/* Int32 one by one (kept as doubles, exactly; integer parameters are few). */
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                        const fmi3Int32 values[], size_t n_values) {
    if (n_values != n) return refuse(c, "fmi3SetInt32", "nValues is not nValueReferences "
                                     "(this FMU has no arrays)");
    for (size_t k = 0; k < n; k++) {
        double number = values[k];
        if (instance_set(core(c), "fmi3SetInt32", "Int32", INTEGER, vr + k, 1, &number) != 0)
            return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                         fmi3String values[], size_t n_values) {
    if (n_values != n) return refuse(c, "fmi3GetString", "nValues is not nValueReferences "
                                     "(this FMU has no arrays)");
    return status(instance_get_texts(core(c), "fmi3GetString", vr, n, values));
}

fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                         const fmi3String values[], size_t n_values) {
    if (n_values != n) return refuse(c, "fmi3SetString", "nValues is not nValueReferences "
                                     "(this FMU has no arrays)");
    return status(instance_set_texts(core(c), "fmi3SetString", vr, n, values));
}

/* The types this FMU has no variables of: their accessors refuse every reference. */
#define NO_VARIABLES_OF(TYPE, CTYPE)                                                       \
    fmi3Status fmi3Get##TYPE(fmi3Instance c, const fmi3ValueReference vr[], size_t n,     \
                             CTYPE values[], size_t n_values) {                           \
        (void)values; (void)n_values;                                                     \
        return status(instance_no_variables(core(c), "fmi3Get" #TYPE, #TYPE, vr, n, 1));  \
    }                                                                                     \
    fmi3Status fmi3Set##TYPE(fmi3Instance c, const fmi3ValueReference vr[], size_t n,     \
                             const CTYPE values[], size_t n_values) {                     \
        (void)values; (void)n_values;                                                     \
        return status(instance_no_variables(core(c), "fmi3Set" #TYPE, #TYPE, vr, n, 0));  \
    }
NO_VARIABLES_OF(Float32, fmi3Float32)
NO_VARIABLES_OF(Int8, fmi3Int8)
NO_VARIABLES_OF(UInt8, fmi3UInt8)
NO_VARIABLES_OF(Int16, fmi3Int16)
NO_VARIABLES_OF(UInt16, fmi3UInt16)
NO_VARIABLES_OF(UInt32, fmi3UInt32)
NO_VARIABLES_OF(Int64, fmi3Int64)
NO_VARIABLES_OF(UInt64, fmi3UInt64)
NO_VARIABLES_OF(Boolean, fmi3Boolean)

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                         size_t sizes[], fmi3Binary values[], size_t n_values) {
    (void)sizes; (void)values; (void)n_values;
    return status(instance_no_variables(core(c), "fmi3GetBinary", "Binary", vr, n, 1));
}

fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                         const size_t sizes[], const fmi3Binary values[], size_t n_values) {
    (void)sizes; (void)values; (void)n_values;
    return status(instance_no_variables(core(c), "fmi3SetBinary", "Binary", vr, n, 0));
}

fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                        fmi3Clock values[]) {
    (void)values;
    return status(instance_no_variables(core(c), "fmi3GetClock", "Clock", vr, n, 1));
}

fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                        const fmi3Clock values[]) {
    (void)values;
    return status(instance_no_variables(core(c), "fmi3SetClock", "Clock", vr, n, 0));
}

/* ------------------------------------------------------------------ step */
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h,
                      fmi3Boolean no_rollback, fmi3Boolean *event_handling_needed,
                      fmi3Boolean *terminate, fmi3Boolean *early_return,
                      fmi3Float64 *last_successful_time) {
    (void)no_rollback;
    int result = instance_step(core(c), t, h);
    if (event_handling_needed != NULL) *event_handling_needed = fmi3False;
    if (terminate != NULL) *terminate = fmi3False;
    if (early_return != NULL) *early_return = fmi3False;
    if (last_successful_time != NULL) *last_successful_time = core(c)->block.time;
    return status(result);
}

fmi3Status fmi3EnterStepMode(fmi3Instance c) {
    return refuse(c, "fmi3EnterStepMode", "this FMU has no event mode (eventModeUsed is "
                  "false)");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                    const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t n_values) {
    (void)vr; (void)n; (void)orders; (void)values; (void)n_values;
    return refuse(c, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0");
}

/* ------------------------------------------------------------------ saved state */
fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *state) {
    return status(instance_get_state(core(c), "fmi3GetFMUState", state));
}

fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state) {
    return status(instance_restore(core(c), "fmi3SetFMUState", state));
}

fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *state) {
    (void)c;
    instance_free_state(state);
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState state, size_t *size) {
    (void)c; (void)state;
    *size = instance_state_bytes();
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState state, fmi3Byte bytes[], size_t size) {
    return status(instance_serialize_state(core(c), "fmi3SerializeFMUState", state, bytes, size));
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte bytes[], size_t size, fmi3FMUState *state) {
    return status(instance_deserialize_state(core(c), "fmi3DeserializeFMUState", bytes, size, state));
}

/* ------------------------------------------------------------------ not supported */
#define NOT_SUPPORTED(NAME, WHY, PARAMETERS, ...)                                          \
    fmi3Status NAME PARAMETERS {                                                          \
        __VA_ARGS__;                                                                      \
        return refuse(c, #NAME, WHY);                                                     \
    }
NOT_SUPPORTED(fmi3GetNumberOfVariableDependencies, "the model description lists them",
              (fmi3Instance c, fmi3ValueReference vr, size_t *n), (void)vr, (void)n)
NOT_SUPPORTED(fmi3GetVariableDependencies, "the model description lists them",
              (fmi3Instance c, fmi3ValueReference dependent, size_t dependent_elements[],
               fmi3ValueReference independents[], size_t independent_elements[],
               fmi3DependencyKind kinds[], size_t n),
              (void)dependent, (void)dependent_elements, (void)independents,
              (void)independent_elements, (void)kinds, (void)n)
NOT_SUPPORTED(fmi3GetDirectionalDerivative, "providesDirectionalDerivatives is false",
              (fmi3Instance c, const fmi3ValueReference unknowns[], size_t n_unknowns,
               const fmi3ValueReference knowns[], size_t n_knowns, const fmi3Float64 seed[],
               size_t n_seed, fmi3Float64 sensitivity[], size_t n_sensitivity),
              (void)unknowns, (void)n_unknowns, (void)knowns, (void)n_knowns, (void)seed,
              (void)n_seed, (void)sensitivity, (void)n_sensitivity)
NOT_SUPPORTED(fmi3GetAdjointDerivative, "providesAdjointDerivatives is false",
              (fmi3Instance c, const fmi3ValueReference unknowns[], size_t n_unknowns,
               const fmi3ValueReference knowns[], size_t n_knowns, const fmi3Float64 seed[],
               size_t n_seed, fmi3Float64 sensitivity[], size_t n_sensitivity),
              (void)unknowns, (void)n_unknowns, (void)knowns, (void)n_knowns, (void)seed,
              (void)n_seed, (void)sensitivity, (void)n_sensitivity)
NOT_SUPPORTED(fmi3EnterConfigurationMode, "this FMU has no structural parameters",
              (fmi3Instance c), (void)0)
NOT_SUPPORTED(fmi3ExitConfigurationMode, "this FMU has no structural parameters",
              (fmi3Instance c), (void)0)
NOT_SUPPORTED(fmi3GetIntervalDecimal, "this FMU has no clocks",
              (fmi3Instance c, const fmi3ValueReference vr[], size_t n,
               fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]),
              (void)vr, (void)n, (void)intervals, (void)qualifiers)
NOT_SUPPORTED(fmi3GetIntervalFraction, "this FMU has no clocks",
              (fmi3Instance c, const fmi3ValueReference vr[], size_t n,
               fmi3UInt64 counters[], fmi3UInt64 resolutions[],
               fmi3IntervalQualifier qualifiers[]),
              (void)vr, (void)n, (void)counters, (void)resolutions, (void)qualifiers)
NOT_SUPPORTED(fmi3GetShiftDecimal, "this FMU has no clocks",
              (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 shifts[]),
              (void)vr, (void)n, (void)shifts)
NOT_SUPPORTED(fmi3GetShiftFraction, "this FMU has no clocks",
              (fmi3Instance c, const fmi3ValueReference vr[], size_t n,
               fmi3UInt64 counters[], fmi3UInt64 resolutions[]),
              (void)vr, (void)n, (void)counters, (void)resolutions)
NOT_SUPPORTED(fmi3SetIntervalDecimal, "this FMU has no clocks",
              (fmi3Instance c, const fmi3ValueReference vr[], size_t n,
               const fmi3Float64 intervals[]),
              (void)vr, (void)n, (void)intervals)
NOT_SUPPORTED(fmi3SetIntervalFraction, "this FMU has no clocks",
              (fmi3Instance c, const fmi3ValueReference vr[], size_t n,
               const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]),
              (void)vr, (void)n, (void)counters, (void)resolutions)
NOT_SUPPORTED(fmi3SetShiftDecimal, "this FMU has no clocks",
              (fmi3Instance c, const fmi3ValueReference vr[], size_t n,
               const fmi3Float64 shifts[]),
              (void)vr, (void)n, (void)shifts)
NOT_SUPPORTED(fmi3SetShiftFraction, "this FMU has no clocks",
              (fmi3Instance c, const fmi3ValueReference vr[], size_t n,
               const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]),
              (void)vr, (void)n, (void)counters, (void)resolutions)
NOT_SUPPORTED(fmi3EvaluateDiscreteStates, "this FMU has no event mode", (fmi3Instance c),
              (void)0)
NOT_SUPPORTED(fmi3UpdateDiscreteStates, "this FMU has no event mode",
              (fmi3Instance c, fmi3Boolean *update, fmi3Boolean *terminate,
               fmi3Boolean *nominals, fmi3Boolean *values, fmi3Boolean *next_defined,
               fmi3Float64 *next),
              (void)update, (void)terminate, (void)nominals, (void)values,
              (void)next_defined, (void)next)
NOT_SUPPORTED(fmi3EnterEventMode, "this FMU has no event mode", (fmi3Instance c), (void)0)
NOT_SUPPORTED(fmi3ActivateModelPartition, "this FMU supports co-simulation only",
              (fmi3Instance c, fmi3ValueReference clock, fmi3Float64 time),
              (void)clock, (void)time)
NOT_SUPPORTED(fmi3EnterContinuousTimeMode, "this FMU supports co-simulation only",
              (fmi3Instance c), (void)0)
NOT_SUPPORTED(fmi3CompletedIntegratorStep, "this FMU supports co-simulation only",
              (fmi3Instance c, fmi3Boolean no_rollback, fmi3Boolean *event,
               fmi3Boolean *terminate),
              (void)no_rollback, (void)event, (void)terminate)
NOT_SUPPORTED(fmi3SetTime, "this FMU supports co-simulation only",
              (fmi3Instance c, fmi3Float64 time), (void)time)
NOT_SUPPORTED(fmi3SetContinuousStates, "this FMU supports co-simulation only",
              (fmi3Instance c, const fmi3Float64 states[], size_t n), (void)states, (void)n)
NOT_SUPPORTED(fmi3GetContinuousStateDerivatives, "this FMU supports co-simulation only",
              (fmi3Instance c, fmi3Float64 derivatives[], size_t n),
              (void)derivatives, (void)n)
NOT_SUPPORTED(fmi3GetEventIndicators, "this FMU supports co-simulation only",
              (fmi3Instance c, fmi3Float64 indicators[], size_t n), (void)indicators, (void)n)
NOT_SUPPORTED(fmi3GetContinuousStates, "this FMU supports co-simulation only",
              (fmi3Instance c, fmi3Float64 states[], size_t n), (void)states, (void)n)
NOT_SUPPORTED(fmi3GetNominalsOfContinuousStates, "this FMU supports co-simulation only",
              (fmi3Instance c, fmi3Float64 nominals[], size_t n), (void)nominals, (void)n)
NOT_SUPPORTED(fmi3GetNumberOfEventIndicators, "this FMU supports co-simulation only",
              (fmi3Instance c, size_t *n), (void)n)
NOT_SUPPORTED(fmi3GetNumberOfContinuousStates, "this FMU supports co-simulation only",
              (fmi3Instance c, size_t *n), (void)n)

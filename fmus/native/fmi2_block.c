/*
 * FMI 2.0 co-simulation interface of a native manipulator-cosim FMU (the C counterpart
 * of fmus/slave.py): each call mapped onto instance.h. A refused or failed call returns
 * fmi2Error (C can, unlike pythonfmu), a refused or failed step fmi2Discard (as the
 * Python build's).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "instance.h"

typedef struct {
    fmi2CallbackFunctions callbacks;
    Instance *core;
} Fmi2Instance;

static void log_line(void *host, const char *instance, const char *line) {
    const fmi2CallbackFunctions *callbacks = host;
    if (callbacks->logger != NULL)
        callbacks->logger(callbacks->componentEnvironment, instance, fmi2Error,
                          "logStatusError", line);
}

static Instance *core(fmi2Component c) { return ((Fmi2Instance *)c)->core; }

static fmi2Status status(int result) { return result == 0 ? fmi2OK : fmi2Error; }

static fmi2Status refuse(fmi2Component c, const char *call, const char *reason) {
    return status(instance_refuse(core(c), call, reason));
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
        log_line((void *)callbacks, name, line);
        return NULL;
    }
    Fmi2Instance *instance = calloc(1, sizeof *instance);
    if (instance == NULL) return NULL;
    instance->callbacks = *callbacks;
    instance->core = instance_new(name, "fmi2", log_line, &instance->callbacks);
    if (instance->core == NULL) {
        free(instance);
        return NULL;
    }
    return instance;
}

void fmi2FreeInstance(fmi2Component c) {
    if (c == NULL) return;
    instance_free(core(c));
    free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined,
                               fmi2Real tolerance, fmi2Real start, fmi2Boolean stop_defined,
                               fmi2Real stop) {
    (void)tolerance_defined; (void)tolerance; (void)stop_defined; (void)stop;
    return status(instance_start_at(core(c), "fmi2SetupExperiment", start,
                                    "it is allowed once, before fmi2EnterInitializationMode"));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    return status(instance_enter_initialization(core(c), "fmi2EnterInitializationMode"));
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    return status(instance_exit_initialization(core(c), "fmi2ExitInitializationMode"));
}

fmi2Status fmi2Terminate(fmi2Component c) {
    return status(instance_terminate(core(c), "fmi2Terminate"));
}

fmi2Status fmi2Reset(fmi2Component c) {
    instance_reset(core(c));
    return fmi2OK;
}

/* ------------------------------------------------------------------ values */
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       fmi2Real value[]) {
    return status(instance_get(core(c), "fmi2GetReal", "real", REAL, vr, n, value));
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real value[]) {
    return status(instance_set(core(c), "fmi2SetReal", "real", REAL, vr, n, value));
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer value[]) {
    return status(instance_get_integers(core(c), "fmi2GetInteger", "Integer", vr, n, value));
}

/* Integers one by one (kept as doubles, exactly; integer parameters are few). */
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer value[]) {
    for (size_t k = 0; k < n; k++) {
        double number = value[k];
        if (instance_set(core(c), "fmi2SetInteger", "Integer", INTEGER, vr + k, 1,
                         &number) != 0)
            return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         fmi2String value[]) {
    return status(instance_get_texts(core(c), "fmi2GetString", vr, n, value));
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         const fmi2String value[]) {
    return status(instance_set_texts(core(c), "fmi2SetString", vr, n, value));
}

/* No Boolean variables: their accessors refuse every reference. */
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Boolean value[]) {
    (void)value;
    return status(instance_no_variables(core(c), "fmi2GetBoolean", "Boolean", vr, n, 1));
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Boolean value[]) {
    (void)value;
    return status(instance_no_variables(core(c), "fmi2SetBoolean", "Boolean", vr, n, 0));
}

/* ------------------------------------------------------------------ step */
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_rollback) {
    (void)no_rollback;
    return instance_step(core(c), t, h) == 0 ? fmi2OK : fmi2Discard;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    return refuse(c, "fmi2CancelStep", "this FMU never returns fmi2Pending");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return refuse(c, "fmi2GetStatus", "not supported (no asynchronous steps)");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    if (s != fmi2LastSuccessfulTime)
        return refuse(c, "fmi2GetRealStatus", "only fmi2LastSuccessfulTime is known");
    *value = core(c)->block.time;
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
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    return status(instance_get_state(core(c), "fmi2GetFMUstate", state));
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    return status(instance_restore(core(c), "fmi2SetFMUstate", state));
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    (void)c;
    instance_free_state(state);
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    (void)c; (void)state;
    *size = instance_state_bytes();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    return status(instance_serialize_state(core(c), "fmi2SerializeFMUstate", state, bytes, size));
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    return status(instance_deserialize_state(core(c), "fmi2DeSerializeFMUstate", bytes, size, state));
}

/* ------------------------------------------------------------------ not supported */
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[],
                                        size_t nu, const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real du[], fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)du; (void)dz;
    return refuse(c, "fmi2GetDirectionalDerivative", "providesDirectionalDerivative is false");
}

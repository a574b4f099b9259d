/*
 * FMI 2.0 loader of a manipulator-cosim FMU: the FMU's shared library as a host loads it.
 *
 * pythonfmu's library (shipped next to this one as <id>_pythonfmu.so) calls the Python C
 * API but does not link libpython: in a host process without libpython it crashes at its
 * first call. This loader is what the host loads instead. In fmi2Instantiate, unless the
 * process already runs Python, it loads the libpython named in the FMU's resources
 * (mcosim_host.txt) with RTLD_GLOBAL, so that numpy's extension modules resolve against
 * it too, sets PYTHONPATH if the host has none, then loads pythonfmu's library and
 * forwards every FMI call to it (loader_common.h). If libpython or the library cannot be loaded, fmi2Instantiate logs why
 * (status fmi2Error, category logStatusError) and returns NULL: the host carries on.
 */
#include "loader_common.h"

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef int fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status,
                                   fmi2String, fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *allocateMemory;
    void *freeMemory;
    void *stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

/* Every forwarded function: return type, name, parameter list, argument list. */
#define FMI2_FUNCTIONS(X) \
    X(fmi2Status, fmi2SetDebugLogging, (fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]), (c, on, n, cat)) \
    X(fmi2Status, fmi2SetupExperiment, (fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd, fmi2Real t1), (c, td, tol, t0, sd, t1)) \
    X(fmi2Status, fmi2EnterInitializationMode, (fmi2Component c), (c)) \
    X(fmi2Status, fmi2ExitInitializationMode, (fmi2Component c), (c)) \
    X(fmi2Status, fmi2Terminate, (fmi2Component c), (c)) \
    X(fmi2Status, fmi2Reset, (fmi2Component c), (c)) \
    X(fmi2Status, fmi2GetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]), (c, vr, n, v)) \
    X(fmi2Status, fmi2GetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]), (c, vr, n, v)) \
    X(fmi2Status, fmi2GetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]), (c, vr, n, v)) \
    X(fmi2Status, fmi2GetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]), (c, vr, n, v)) \
    X(fmi2Status, fmi2SetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]), (c, vr, n, v)) \
    X(fmi2Status, fmi2SetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]), (c, vr, n, v)) \
    X(fmi2Status, fmi2SetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]), (c, vr, n, v)) \
    X(fmi2Status, fmi2SetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]), (c, vr, n, v)) \
    X(fmi2Status, fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s)) \
    X(fmi2Status, fmi2SetFMUstate, (fmi2Component c, fmi2FMUstate s), (c, s)) \
    X(fmi2Status, fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s)) \
    X(fmi2Status, fmi2SerializedFMUstateSize, (fmi2Component c, fmi2FMUstate s, size_t *n), (c, s, n)) \
    X(fmi2Status, fmi2SerializeFMUstate, (fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n), (c, s, b, n)) \
    X(fmi2Status, fmi2DeSerializeFMUstate, (fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s), (c, b, n, s)) \
    X(fmi2Status, fmi2GetDirectionalDerivative, (fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference k[], size_t nk, const fmi2Real dk[], fmi2Real du[]), (c, u, nu, k, nk, dk, du)) \
    X(fmi2Status, fmi2SetRealInputDerivatives, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]), (c, vr, n, o, v)) \
    X(fmi2Status, fmi2GetRealOutputDerivatives, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]), (c, vr, n, o, v)) \
    X(fmi2Status, fmi2DoStep, (fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no), (c, t, h, no)) \
    X(fmi2Status, fmi2CancelStep, (fmi2Component c), (c)) \
    X(fmi2Status, fmi2GetStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Status *v), (c, k, v)) \
    X(fmi2Status, fmi2GetRealStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Real *v), (c, k, v)) \
    X(fmi2Status, fmi2GetIntegerStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Integer *v), (c, k, v)) \
    X(fmi2Status, fmi2GetBooleanStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v), (c, k, v)) \
    X(fmi2Status, fmi2GetStringStatus, (fmi2Component c, const fmi2StatusKind k, fmi2String *v), (c, k, v))

#define POINTER(ret, name, params, args) static ret (*real_##name) params;
FMI2_FUNCTIONS(POINTER)
static fmi2Component (*real_fmi2Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                             const fmi2CallbackFunctions *, fmi2Boolean,
                                             fmi2Boolean);
static void (*real_fmi2FreeInstance)(fmi2Component);
static void *library;

/* Calls the real function once the library is loaded; before that no instance exists
 * that a host could pass, and a call is an error. */
#define FORWARD(ret, name, params, args) \
    EXPORT ret name params { return real_##name ? real_##name args : fmi2Error; }
FMI2_FUNCTIONS(FORWARD)

EXPORT void fmi2FreeInstance(fmi2Component c) {
    if (real_fmi2FreeInstance != NULL) real_fmi2FreeInstance(c);
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

static void report(const fmi2CallbackFunctions *f, fmi2String instance, const char *what,
                   const char *why) {
    if (f != NULL && f->logger != NULL)
        f->logger(f->componentEnvironment, instance, fmi2Error, "logStatusError",
                  "%s: %s", what, why);
}

/* The folder of file:// URI ``uri`` (or of a plain path), into ``out``. */
static int uri_path(const char *uri, char *out, size_t size) {
    const char *path = uri;
    if (strncmp(uri, "file://", 7) == 0) {
        path = uri + 7;
        if (strncmp(path, "localhost/", 10) == 0) path += 9;
    }
    size_t j = 0;
    for (size_t i = 0; path[i] != '\0' && j + 1 < size; ++i) {
        if (path[i] == '%' && path[i + 1] && path[i + 2]) {  /* %XX escapes */
            char hex[3] = {path[i + 1], path[i + 2], 0};
            out[j++] = (char)strtol(hex, NULL, 16);
            i += 2;
        } else {
            out[j++] = path[i];
        }
    }
    out[j] = '\0';
    return j > 0;
}

static int load(const char *resources, const fmi2CallbackFunctions *f, fmi2String instance) {
    char folder[4096], why[8192];
    if (!uri_path(resources, folder, sizeof folder)) {
        report(f, instance, "fmi2Instantiate", "no resource location given");
        return 0;
    }
    library = mcosim_load(folder, (void *)&load, why, sizeof why);
    if (library == NULL) {
        report(f, instance, "fmi2Instantiate", why);
        return 0;
    }
#define RESOLVE(ret, name, params, args) real_##name = (ret (*) params)dlsym(library, #name);
    FMI2_FUNCTIONS(RESOLVE)
    real_fmi2Instantiate = dlsym(library, "fmi2Instantiate");
    real_fmi2FreeInstance = dlsym(library, "fmi2FreeInstance");
    if (real_fmi2Instantiate == NULL || real_fmi2DoStep == NULL) {
        report(f, instance, "fmi2Instantiate", "pythonfmu's library lacks FMI functions");
        return 0;
    }
    return 1;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String instance, fmi2Type type, fmi2String guid,
                                     fmi2String resources, const fmi2CallbackFunctions *f,
                                     fmi2Boolean visible, fmi2Boolean logging) {
    if (library == NULL && !load(resources ? resources : "", f, instance)) return NULL;
    return real_fmi2Instantiate(instance, type, guid, resources, f, visible, logging);
}

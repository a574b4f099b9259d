/* Replays the FMI 2.0 calls one FMU received in a scenario run (native_models.py records
 * them) on that FMU's native library, with no Python in the loop: the model's own cost
 * per call (and the runtime's: fmus/native), nothing of the master or of ctypes.
 *
 *     native_replay LIBRARY TRACE REPETITIONS [VALUES]
 *
 * TRACE: the lines "I start", "R n vr value ...", "N n vr value ..." (Integer), "B ..."
 * (Boolean), "S n vr text ..." (String), "E", "X" (enter, exit initialisation), "G n vr
 * ..." (GetReal), "D t h" (DoStep). Each repetition instantiates the FMU anew and makes
 * every call; the calls of step mode (after "X") are timed. Prints one line: the mean
 * microseconds of a doStep, a GetReal and a SetReal in the fastest repetition of each
 * (robust to other load on the machine), and how many of each one repetition makes.
 * VALUES: every value got in the first repetition, as doubles (to compare builds bit for
 * bit). */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

#define MAX_VALUES 4096

typedef struct {
    char op;
    int n;
    unsigned int *vr;
    double *v, a, b;
    char **texts;
} Call;

static void logger(fmi2ComponentEnvironment environment, fmi2String instance,
                   fmi2Status status, fmi2String category, fmi2String message, ...) {
    (void)environment, (void)instance, (void)category;
    fprintf(stderr, "[%d] %s\n", status, message);
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The calls of ``path``; their number in *count. */
static Call *read_trace(const char *path, size_t *count) {
    FILE *file = fopen(path, "r");
    static char line[1 << 16];
    Call *calls = NULL;
    size_t capacity = 0;
    *count = 0;
    if (file == NULL) return NULL;
    while (fgets(line, sizeof line, file)) {
        if (*count == capacity)
            calls = realloc(calls, (capacity = capacity ? 2 * capacity : 1024) * sizeof *calls);
        Call *c = &calls[(*count)++];
        char *p = line + 1;
        memset(c, 0, sizeof *c);
        c->op = line[0];
        if (c->op == 'I') c->a = strtod(p, &p);
        if (c->op == 'D') c->a = strtod(p, &p), c->b = strtod(p, &p);
        if (strchr("RNBSG", c->op) == NULL) continue;
        c->n = (int)strtol(p, &p, 10);
        c->vr = calloc((size_t)c->n + 1, sizeof *c->vr);
        c->v = calloc((size_t)c->n + 1, sizeof *c->v);
        c->texts = calloc((size_t)c->n + 1, sizeof *c->texts);
        for (int k = 0; k < c->n; k++) {
            c->vr[k] = (unsigned int)strtoul(p, &p, 10);
            if (c->op == 'S') {
                char *end;
                while (*p == ' ') p++;
                for (end = p; *end && *end != ' ' && *end != '\n'; end++) {}
                c->texts[k] = strndup(p, (size_t)(end - p));
                p = end;
            } else if (c->op != 'G') {
                c->v[k] = strtod(p, &p);
            }
        }
    }
    fclose(file);
    return calls;
}

int main(int argc, char **argv) {
    if (argc < 4) {
        fprintf(stderr, "usage: native_replay LIBRARY TRACE REPETITIONS [VALUES]\n");
        return 2;
    }
    size_t count;
    Call *calls = read_trace(argv[2], &count);
    void *library = dlopen(argv[1], RTLD_NOW);
    if (calls == NULL || library == NULL) {
        fprintf(stderr, "cannot read %s or load %s\n", argv[2], argv[1]);
        return 1;
    }
#define FUNCTION(name) name##TYPE *name = (name##TYPE *)dlsym(library, #name)
    FUNCTION(fmi2Instantiate); FUNCTION(fmi2SetupExperiment);
    FUNCTION(fmi2EnterInitializationMode); FUNCTION(fmi2ExitInitializationMode);
    FUNCTION(fmi2SetReal); FUNCTION(fmi2SetInteger); FUNCTION(fmi2SetBoolean);
    FUNCTION(fmi2SetString); FUNCTION(fmi2GetReal); FUNCTION(fmi2DoStep);
    FUNCTION(fmi2Terminate); FUNCTION(fmi2FreeInstance);
    const char *guid = dlsym(library, "MODEL_GUID");  /* the runtime's (instance.h) */
    int repetitions = atoi(argv[3]);
    FILE *out = argc > 4 ? fopen(argv[4], "wb") : NULL;
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    double best[3] = {1e300, 1e300, 1e300}, values[MAX_VALUES];
    long calls_of[3] = {0, 0, 0};  /* doStep, GetReal, SetReal in step mode */
    int integers[MAX_VALUES];
    for (int r = 0; r < repetitions; r++) {
        fmi2Component component = NULL;
        double spent[3] = {0.0, 0.0, 0.0};
        int stepping = 0;
        calls_of[0] = calls_of[1] = calls_of[2] = 0;
        for (size_t i = 0; i < count; i++) {
            const Call *c = &calls[i];
            fmi2Status status = fmi2OK;
            int kind = -1;
            double start = now();
            switch (c->op) {
            case 'I':
                component = fmi2Instantiate("replay", fmi2CoSimulation, guid, "", &callbacks,
                                            fmi2False, fmi2True);
                status = component == NULL ? fmi2Error
                         : fmi2SetupExperiment(component, fmi2False, 0.0, c->a, fmi2False, 0.0);
                break;
            case 'E': status = fmi2EnterInitializationMode(component); break;
            case 'X': status = fmi2ExitInitializationMode(component), stepping = 1; break;
            case 'R': status = fmi2SetReal(component, c->vr, (size_t)c->n, c->v), kind = 2; break;
            case 'N': case 'B':
                for (int k = 0; k < c->n; k++) integers[k] = (int)c->v[k];
                status = (c->op == 'N' ? fmi2SetInteger : fmi2SetBoolean)(
                    component, c->vr, (size_t)c->n, integers);
                break;
            case 'S':
                status = fmi2SetString(component, c->vr, (size_t)c->n,
                                       (const fmi2String *)c->texts);
                break;
            case 'G':
                status = fmi2GetReal(component, c->vr, (size_t)c->n, values), kind = 1;
                if (out != NULL && r == 0) fwrite(values, sizeof *values, (size_t)c->n, out);
                break;
            case 'D': status = fmi2DoStep(component, c->a, c->b, fmi2True), kind = 0; break;
            }
            if (stepping && kind >= 0) spent[kind] += now() - start, calls_of[kind]++;
            if (status != fmi2OK) {
                fprintf(stderr, "call %zu (%c): status %d\n", i + 1, c->op, status);
                return 1;
            }
        }
        fmi2Terminate(component);
        fmi2FreeInstance(component);
        for (int k = 0; k < 3; k++)
            if (calls_of[k] && spent[k] / calls_of[k] < best[k]) best[k] = spent[k] / calls_of[k];
    }
    if (out != NULL) fclose(out);
    for (int k = 0; k < 3; k++) printf("%.4f %ld ", calls_of[k] ? 1e6 * best[k] : 0.0, calls_of[k]);
    printf("\n");
    return 0;
}

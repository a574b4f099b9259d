/* One instance of a native FMU, FMI-independent (see instance.h). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "instance.h"

#define ERROR_SIZE 1024

Instance *instance_new(const char *name, const char *fmi, ErrorLogger log, void *host) {
    Instance *instance = calloc(1, sizeof *instance);
    double *values = calloc(MODEL_VARIABLE_COUNT, sizeof *values);
    void *state = calloc(1, MODEL.state_size ? MODEL.state_size : 1);
    char *texts = calloc(MODEL_VARIABLE_COUNT, BLOCK_TEXT_SIZE);
    char *error = calloc(1, ERROR_SIZE);
    char *copy = malloc(strlen(name) + 1);
    if (!instance || !values || !texts || !state || !error || !copy) {
        free(instance); free(values); free(texts); free(state); free(error); free(copy);
        return NULL;
    }
    strcpy(copy, name);
    instance->name = copy;
    instance->fmi = fmi;
    instance->log = log;
    instance->host = host;
    instance->block = (Block){.variables = MODEL_VARIABLES, .count = MODEL_VARIABLE_COUNT,
                              .values = values, .texts = texts, .state = state,
                              .error = error,
                              .error_size = ERROR_SIZE};
    instance_reset(instance);
    return instance;
}

void instance_free(Instance *instance) {
    if (instance == NULL) return;
    free(instance->block.values);
    free(instance->block.texts);
    free(instance->block.state);
    free(instance->block.error);
    free(instance->name);
    free(instance);
}

void instance_reset(Instance *instance) {
    for (size_t i = 0; i < MODEL_VARIABLE_COUNT; i++) {
        const Variable *v = &MODEL_VARIABLES[i];
        instance->block.values[i] = v->start;
        if (v->kind == STRING)
            snprintf(instance->block.texts + i * BLOCK_TEXT_SIZE, BLOCK_TEXT_SIZE, "%s",
                     v->choices[(int)v->start]);
    }
    memset(instance->block.state, 0, MODEL.state_size ? MODEL.state_size : 1);
    instance->mode = INSTANTIATED;
    instance->error[0] = '\0';
    instance->block.time = 0.0;
    instance->time_known = instance->built = 0;
    instance->stale = 1;
}

/* ------------------------------------------------------------------ logging */
/* The message goes formatted, as the logger's message argument (hosts differ in whether
 * they format it again; ours never holds a '%'). */
void instance_log(Instance *instance, const char *format, ...) {
    char message[2300], line[2400];
    va_list arguments;
    va_start(arguments, format);
    vsnprintf(message, sizeof message, format, arguments);
    va_end(arguments);
    snprintf(line, sizeof line, "%s: %s", instance->name, message);
    instance->log(instance->host, instance->name, line);
}

int instance_refuse(Instance *instance, const char *call, const char *reason) {
    if (instance->error[0] == '\0')
        snprintf(instance->error, sizeof instance->error, "%s: %s", call, reason);
    instance_log(instance, "%s: %s", call, reason);
    return -1;
}

static const char *state_text(enum Mode mode) {
    switch (mode) {
    case INSTANTIATED: return "before initialisation (the instance is instantiated)";
    case INITIALIZATION: return "in initialization mode";
    case STEPPING: return "after initialisation (the instance is in step mode)";
    default: return "after terminate";
    }
}

/* A call in the wrong state (fmus/block.py, _refuse_in_state). */
static int refuse_in_state(Instance *instance, const char *call, const char *allowed) {
    char reason[320];
    snprintf(reason, sizeof reason, "not allowed %s; %s", state_text(instance->mode), allowed);
    return instance_refuse(instance, call, reason);
}

/* A call that would run the model, refused because the instance failed before
 * (fmus/block.py, _guarded: "refused <call> after an earlier error (<failure>)"). */
static int refuse_after_failure(Instance *instance, const char *call) {
    instance_log(instance, "refused %s after an earlier error (%s)", call, instance->error);
    return -1;
}

/* A hook's failure: the message it reported becomes the failure of the instance. */
static int hook_failed(Instance *instance, const char *call) {
    snprintf(instance->error, sizeof instance->error, "%s: %s", call, instance->block.error);
    instance_log(instance, "%s", instance->error);
    return -1;
}

/* ------------------------------------------------------------------ the model */
/* A string parameter's text among its choices: its position, or -1 with the error
 * reported in the words of fmus/block.py ("... is not one of: a, b"). */
static int check_choice(Block *block, size_t i) {
    const Variable *v = &block->variables[i];
    const char *text = block->texts + i * BLOCK_TEXT_SIZE;
    char listing[512] = "";
    for (int k = 0; v->choices[k] != NULL; k++) {
        if (strcmp(text, v->choices[k]) == 0) return k;
        snprintf(listing + strlen(listing), sizeof listing - strlen(listing), "%s%s",
                 k ? ", " : "", v->choices[k]);
    }
    char quoted[2 * BLOCK_TEXT_SIZE + 2];
    block_text_repr(text, quoted, sizeof quoted);
    return block_invalid(block, "parameter %s = %s is not one of: %s", v->name, quoted,
                         listing);
}

/* The parameters against the model description (fmus/block.py, _check_parameter_ranges):
 * the choices first, then the ranges. */
static int check_parameters(Instance *instance) {
    Block *block = &instance->block;
    for (size_t i = 0; i < block->count; i++) {
        if (block->variables[i].causality != PARAMETER || block->variables[i].kind != STRING)
            continue;
        int choice = check_choice(block, i);
        if (choice < 0) return -1;
        block->values[i] = choice;
    }
    for (size_t i = 0; i < block->count; i++) {
        const Variable *v = &block->variables[i];
        double value = block->values[i];
        if (v->causality != PARAMETER || v->kind == STRING) continue;
        if (!isfinite(value) || value < v->minimum || value > v->maximum) {
            char text[64];
            if (v->kind == INTEGER) snprintf(text, sizeof text, "%.0f", value);
            else block_repr(value, text, sizeof text);
            return block_invalid(block, "parameter %s = %s is out of range: allowed [%g, %g]"
                                 "%s%s", v->name, text, v->minimum, v->maximum,
                                 v->unit[0] ? " " : "", v->unit);
        }
    }
    return 0;
}

/* Outputs all or nothing: on a failure (or a non-finite output) the last values stay. */
static int evaluate(Instance *instance) {
    Block *block = &instance->block;
    double saved[MODEL_VARIABLE_COUNT];
    memcpy(saved, block->values, sizeof saved);
    int status = MODEL.compute_outputs(block);
    size_t bad = 0, first = 0;  /* the non-finite outputs, the first of them */
    for (size_t i = 0; status == 0 && i < block->count; i++)
        if (block->variables[i].causality == OUTPUT && !isfinite(block->values[i]) &&
                bad++ == 0)
            first = i;
    if (bad > 0) {  /* fmus/block.py, _evaluate_outputs: the value as Python writes it */
        char value[8], more[40] = "", context[1024];
        block_repr(block->values[first], value, sizeof value);
        if (bad > 1) snprintf(more, sizeof more, " (and %zu more)", bad - 1);
        block_context(block, context, sizeof context);
        status = block_invalid(block, "output %s = %s is not finite%s (%s)",
                               block->variables[first].name, value, more, context);
    }
    if (status != 0) {
        for (size_t i = 0; i < block->count; i++)
            if (block->variables[i].causality == OUTPUT) block->values[i] = saved[i];
        return -1;
    }
    instance->stale = 0;
    return 0;
}

/* fmus/block.py, _refresh: the model (re)built if a parameter changed, then the outputs. */
static int refresh(Instance *instance) {
    if (!instance->built) {
        if (check_parameters(instance) != 0 || MODEL.build(&instance->block) != 0) return -1;
        instance->built = 1;
    }
    return evaluate(instance);
}

/* ------------------------------------------------------------------ life cycle */
/* A life-cycle call: to mode ``to`` if ``allowed_now``, else refused in its state. */
static int transition(Instance *instance, const char *call, int allowed_now, enum Mode to,
                      const char *allowed) {
    if (!allowed_now) return refuse_in_state(instance, call, allowed);
    instance->mode = to;
    return 0;
}

int instance_start_at(Instance *instance, const char *call, double start,
                      const char *allowed) {
    if (instance->mode != INSTANTIATED) return refuse_in_state(instance, call, allowed);
    if (!isfinite(start)) return instance_refuse(instance, call, "the start time is not finite");
    instance->block.time = start;
    instance->time_known = 1;
    return 0;
}

int instance_enter_initialization(Instance *instance, const char *call) {
    return transition(instance, call, instance->mode == INSTANTIATED, INITIALIZATION,
                      "it is allowed once, after instantiation");
}

int instance_exit_initialization(Instance *instance, const char *call) {
    char allowed[128];
    snprintf(allowed, sizeof allowed, "it is allowed once, after %sEnterInitializationMode",
             instance->fmi);
    if (transition(instance, call, instance->mode == INITIALIZATION, STEPPING, allowed) != 0)
        return -1;
    if (instance->error[0] != '\0') return refuse_after_failure(instance, call);
    return refresh(instance) != 0 ? hook_failed(instance, call) : 0;
}

int instance_terminate(Instance *instance, const char *call) {
    char allowed[128];
    snprintf(allowed, sizeof allowed, "it is allowed once, after %sEnterInitializationMode",
             instance->fmi);
    return transition(instance, call,
                      instance->mode == INITIALIZATION || instance->mode == STEPPING,
                      TERMINATED, allowed);
}

/* ------------------------------------------------------------------ values */
/* The position of the variable of ``kind`` with value reference ``reference``, or -1:
 * at once where the references are the positions (our model descriptions number them
 * so), else by a search of the table. */
static int position(unsigned int reference, enum Kind kind) {
    if (reference < MODEL_VARIABLE_COUNT && MODEL_VARIABLES[reference].reference == reference &&
        MODEL_VARIABLES[reference].kind == kind)
        return (int)reference;
    for (size_t i = 0; i < MODEL_VARIABLE_COUNT; i++)
        if (MODEL_VARIABLES[i].reference == reference && MODEL_VARIABLES[i].kind == kind)
            return (int)i;
    return -1;
}

/* The references of no variable of a get, listed as Python lists them ("1, 2"). */
typedef struct {
    char listing[1024];
    size_t count;
} Unknown;

static void note_unknown(Unknown *unknown, unsigned int reference) {
    size_t used = strlen(unknown->listing);
    snprintf(unknown->listing + used, sizeof unknown->listing - used, "%s%u",
             unknown->count++ ? ", " : "", reference);
}

/* A get that met references of no variable (fmus/block.py, _get_values): every other
 * value read, these read as 0 (or ""), and one refusal naming them all. */
static int refuse_unknown(Instance *instance, const char *call, const char *noun,
                          const Unknown *unknown) {
    char reason[1200];
    if (unknown->count == 0) return 0;
    snprintf(reason, sizeof reason, "value reference(s) [%s] are not %s variables of this "
             "FMU", unknown->listing, noun);
    return instance_refuse(instance, call, reason);
}

int instance_get(Instance *instance, const char *call, const char *noun, enum Kind kind,
                 const unsigned int references[], size_t n, double values[]) {
    Unknown unknown = {"", 0};
    if (kind == REAL && instance->stale && instance->mode != INSTANTIATED &&
            instance->error[0] == '\0' && refresh(instance) != 0)
        return hook_failed(instance, call);
    for (size_t k = 0; k < n; k++) {
        if (kind == REAL && (long)references[k] == MODEL_TIME_REFERENCE) {
            values[k] = instance->block.time;
            continue;
        }
        int i = position(references[k], kind);
        if (i < 0) note_unknown(&unknown, references[k]);
        values[k] = i < 0 ? 0.0 : instance->block.values[i];
    }
    return refuse_unknown(instance, call, noun, &unknown);
}

int instance_get_integers(Instance *instance, const char *call, const char *noun,
                          const unsigned int references[], size_t n, int values[]) {
    double *numbers = malloc((n ? n : 1) * sizeof *numbers);
    if (numbers == NULL) return instance_refuse(instance, call, "out of memory");
    int result = instance_get(instance, call, noun, INTEGER, references, n, numbers);
    for (size_t k = 0; k < n; k++) values[k] = (int)numbers[k];
    free(numbers);
    return result;
}

/* The position of the settable variable of ``kind`` with value reference ``reference``,
 * or -1 with the set refused (no such parameter or input, a parameter after
 * initialisation, anything after terminate). */
static int settable(Instance *instance, const char *call, const char *noun, enum Kind kind,
                    unsigned int reference) {
    char reason[160];
    if (instance->mode == TERMINATED)
        return instance_refuse(instance, call, "not allowed after terminate; a value can be "
                               "set only before terminate");
    int i = position(reference, kind);
    if (i < 0 || MODEL_VARIABLES[i].causality == OUTPUT) {
        snprintf(reason, sizeof reason, "value reference %u is no %s parameter or input of "
                 "this FMU", reference, noun);
        return instance_refuse(instance, call, reason);
    }
    if (MODEL_VARIABLES[i].causality == PARAMETER && instance->mode == STEPPING) {
        char named[160];
        snprintf(reason, sizeof reason, "parameter %s is fixed: it cannot change after "
                 "initialisation", MODEL_VARIABLES[i].name);
        snprintf(named, sizeof named, "%sSet(%s)", instance->fmi, MODEL_VARIABLES[i].name);
        return instance_refuse(instance, named, reason);
    }
    if (MODEL_VARIABLES[i].causality == PARAMETER) instance->built = 0;
    instance->stale = 1;
    return i;
}

int instance_set(Instance *instance, const char *call, const char *noun, enum Kind kind,
                 const unsigned int references[], size_t n, const double values[]) {
    for (size_t k = 0; k < n; k++) {
        int i = settable(instance, call, noun, kind, references[k]);
        if (i < 0) return -1;
        instance->block.values[i] = values[k];
    }
    return 0;
}

int instance_get_texts(Instance *instance, const char *call, const unsigned int references[],
                       size_t n, const char *values[]) {
    Unknown unknown = {"", 0};
    for (size_t k = 0; k < n; k++) {
        int i = position(references[k], STRING);
        if (i < 0) note_unknown(&unknown, references[k]);
        values[k] = i < 0 ? "" : instance->block.texts + (size_t)i * BLOCK_TEXT_SIZE;
    }
    return refuse_unknown(instance, call, "String", &unknown);
}

int instance_set_texts(Instance *instance, const char *call, const unsigned int references[],
                       size_t n, const char *const values[]) {
    for (size_t k = 0; k < n; k++) {
        int i = settable(instance, call, "String", STRING, references[k]);
        if (i < 0) return -1;
        if (values[k] == NULL || strlen(values[k]) >= BLOCK_TEXT_SIZE) {
            char reason[200];
            if (values[k] == NULL)
                snprintf(reason, sizeof reason, "the value of %s is missing (NULL)",
                         MODEL_VARIABLES[i].name);
            else
                snprintf(reason, sizeof reason, "the value of %s is longer than the %d bytes "
                         "this native build holds", MODEL_VARIABLES[i].name,
                         BLOCK_TEXT_SIZE - 1);
            return instance_refuse(instance, call, reason);
        }
        strcpy(instance->block.texts + (size_t)i * BLOCK_TEXT_SIZE, values[k]);
    }
    return 0;
}

int instance_no_variables(Instance *instance, const char *call, const char *noun,
                          const unsigned int references[], size_t n, int get) {
    char reason[160];
    if (n == 0) return 0;
    if (get)
        snprintf(reason, sizeof reason, "value reference(s) [%u] are not %s variables of "
                 "this FMU", references[0], noun);
    else
        snprintf(reason, sizeof reason, "value reference %u is no %s parameter or input of "
                 "this FMU", references[0], noun);
    return instance_refuse(instance, call, reason);
}

/* ------------------------------------------------------------------ step */
/* Why a step from t by h is not allowed now ("" if it is): fmus/block.py, _step_refusal. */
static void step_refusal(const Instance *instance, double t, double h, char *reason,
                         size_t size) {
    double time = instance->block.time;
    if (instance->mode != STEPPING)
        snprintf(reason, size, "not allowed %s; a step is allowed after "
                 "%sExitInitializationMode and before %sTerminate",
                 state_text(instance->mode), instance->fmi, instance->fmi);
    else if (!(isfinite(h) && h > 0.0))
        snprintf(reason, size, "the communication step size %g s is not finite and > 0", h);
    else if (!isfinite(t))
        snprintf(reason, size, "the current communication point %g s is not finite", t);
    else if (instance->time_known && fabs(t - time) > 1e-9 * fmax(fmax(fabs(t), fabs(time)), h))
        snprintf(reason, size, "the current communication point t = %.17g s is not where the "
                 "previous step ended (%.17g s): FMI requires the previous point plus the "
                 "step size, and this FMU cannot go back or skip ahead", t, time);
    else
        reason[0] = '\0';
}

/* The name of the step from t in messages: "fmi2DoStep at t = 0.5 s". */
static void step_call(const Instance *instance, double t, char *call, size_t size) {
    snprintf(call, size, "%sDoStep at t = %.9g s", instance->fmi, t);
}

/* A model hook of the step from t failed: its error, named by the step. */
static int step_failed(Instance *instance, double t) {
    char call[64];
    step_call(instance, t, call, sizeof call);
    return hook_failed(instance, call);
}

int instance_step(Instance *instance, double t, double h) {
    char call[64], reason[512];
    if (instance->error[0] != '\0') {
        step_call(instance, t, call, sizeof call);
        return refuse_after_failure(instance, call);
    }
    step_refusal(instance, t, h, reason, sizeof reason);
    if (reason[0] != '\0') {
        step_call(instance, t, call, sizeof call);
        return instance_refuse(instance, call, reason);
    }
    /* the order of fmus/block.py, _step; the call's name is formatted only on a failure */
    if ((!instance->built || (MODEL.commits_sample && instance->stale)) && refresh(instance) != 0)
        return step_failed(instance, t);
    if (MODEL.advance != NULL && MODEL.advance(&instance->block, t, h) != 0)
        return step_failed(instance, t);
    instance->block.time = t + h;
    instance->time_known = 1;
    if (!(MODEL.memoryless && !instance->stale) && evaluate(instance) != 0)
        return step_failed(instance, t);
    if (MODEL.stepped != NULL && MODEL.stepped(&instance->block) != 0)
        return step_failed(instance, t);
    return 0;
}

/* ------------------------------------------------------------------ saved state */
/* Everything that defines the instance's future (fmus/block.py: values, the model's
 * state, the time, the mode, the failure, the stale and built flags), after a header
 * naming the GUID and the sizes (a state of another FMU or build is refused). */
typedef struct {
    char magic[16];  /* "mcosim-state-1" */
    char guid[64];
    size_t values, state;  /* counts: doubles, bytes */
    enum Mode mode;
    double time;
    int time_known, stale, built;
    char error[2048];
} StateHeader;

/* After the header: the values, the texts, the model's state. */
#define VALUES_BYTES (MODEL_VARIABLE_COUNT * sizeof(double))
#define TEXTS_BYTES (MODEL_VARIABLE_COUNT * BLOCK_TEXT_SIZE)

size_t instance_state_bytes(void) {
    return sizeof(StateHeader) + VALUES_BYTES + TEXTS_BYTES + MODEL.state_size;
}

static void header_of(StateHeader *header) {
    memset(header, 0, sizeof *header);
    strcpy(header->magic, "mcosim-state-1");
    snprintf(header->guid, sizeof header->guid, "%s", MODEL_GUID);
    header->values = MODEL_VARIABLE_COUNT;
    header->state = MODEL.state_size;
}

static void save(const Instance *instance, void *bytes) {
    StateHeader header;
    header_of(&header);
    header.mode = instance->mode;
    header.time = instance->block.time;
    header.time_known = instance->time_known;
    header.stale = instance->stale;
    header.built = instance->built;
    memcpy(header.error, instance->error, sizeof header.error);
    unsigned char *out = bytes;
    memcpy(out, &header, sizeof header);
    memcpy(out + sizeof header, instance->block.values, VALUES_BYTES);
    memcpy(out + sizeof header + VALUES_BYTES, instance->block.texts, TEXTS_BYTES);
    memcpy(out + sizeof header + VALUES_BYTES + TEXTS_BYTES, instance->block.state,
           MODEL.state_size);
}

int instance_restore(Instance *instance, const char *call, const void *bytes) {
    StateHeader header, expected;
    if (bytes == NULL) return instance_refuse(instance, call, "refused: no state given");
    memcpy(&header, bytes, sizeof header);
    header_of(&expected);
    if (memcmp(header.magic, expected.magic, sizeof header.magic) != 0 ||
            strcmp(header.guid, expected.guid) != 0 || header.values != expected.values ||
            header.state != expected.state)
        return instance_refuse(instance, call, "refused: the state is of another FMU or build");
    const unsigned char *in = bytes;
    memcpy(instance->block.values, in + sizeof header, VALUES_BYTES);
    memcpy(instance->block.texts, in + sizeof header + VALUES_BYTES, TEXTS_BYTES);
    memcpy(instance->block.state, in + sizeof header + VALUES_BYTES + TEXTS_BYTES,
           MODEL.state_size);
    instance->mode = header.mode;
    instance->block.time = header.time;
    instance->time_known = header.time_known;
    instance->stale = header.stale;
    instance->built = header.built;
    memcpy(instance->error, header.error, sizeof instance->error);
    return 0;
}

int instance_get_state(Instance *instance, const char *call, void **state) {
    void *bytes = *state != NULL ? *state : malloc(instance_state_bytes());
    if (bytes == NULL) return instance_refuse(instance, call, "out of memory");
    save(instance, bytes);
    *state = bytes;
    return 0;
}

void instance_free_state(void **state) {
    if (state == NULL) return;
    free(*state);
    *state = NULL;
}

int instance_serialize_state(Instance *instance, const char *call, const void *state,
                             void *bytes, size_t size) {
    if (size < instance_state_bytes())
        return instance_refuse(instance, call, "the buffer is too small");
    memcpy(bytes, state, instance_state_bytes());
    return 0;
}

int instance_deserialize_state(Instance *instance, const char *call, const void *bytes,
                               size_t size, void **state) {
    if (size != instance_state_bytes())
        return instance_refuse(instance, call, "the bytes are no state of this FMU");
    void *copy = malloc(size);
    if (copy == NULL) return instance_refuse(instance, call, "out of memory");
    memcpy(copy, bytes, size);
    *state = copy;  /* a new state: *state holds nothing of ours on entry */
    return 0;
}

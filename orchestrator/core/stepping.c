/* The master's fixed-step loop in C: `orchestrator.core._stepping`.
 *
 * It runs base steps k_begin .. k_end - 1 of Master._loop (orchestrator/core/master.py)
 * on a Plan that the master fills in (orchestrator/core/compiled_loop.py mirrors these
 * structures with ctypes): the same FMI calls, in the same order, on the same buffers,
 * with the same times, so the results are bit for bit those of the Python loop. It calls
 * the FMUs' fmi2SetReal / fmi2GetReal / fmi2DoStep (FMI 3.0: fmi3SetFloat64,
 * fmi3GetFloat64, fmi3DoStep) through the function pointers fmpy loaded.
 *
 * It stops at the first call that fails (a status worse than Warning, or an error the
 * FMU logged: the instance's logger counts them in *errors_logged), at an FMI 3.0 step
 * that asks to terminate, returns early or needs event handling, and at a step after
 * which a checked output is not finite; it says where in the Plan (the Python side then
 * raises what the Python loop raises). Each completed step's output vector is copied
 * into `rows` for the recorder.
 *
 * The GIL is released while it runs: an FMU that runs Python (pythonfmu) and the
 * loggers (ctypes callbacks) take it when they need it.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

typedef int (*Fmi2Transfer)(void *, const unsigned int *, size_t, double *);
typedef int (*Fmi2DoStep)(void *, double, double, int);
typedef int (*Fmi3Transfer)(void *, const unsigned int *, size_t, double *, size_t);
typedef int (*Fmi3DoStep)(void *, double, double, bool, bool *, bool *, bool *, double *);

/* How one component is stepped: the fields of master.Stepping, with its transfers. */
typedef struct {
    int fmi_version;            /* 2 or 3 */
    void *instance;             /* the fmi2Component / fmi3Instance */
    void *set_real, *get_real, *do_step;
    const unsigned int *in_vr;
    size_t in_nvr, in_size;     /* value references; values (an array's elements count) */
    double *in_values;
    const ptrdiff_t *sources;   /* positions in y of its inputs; NULL: in_values is in y */
    const unsigned int *out_vr;
    size_t out_nvr, out_size;
    double *out_values;         /* y + where itself when it publishes at once */
    ptrdiff_t where;            /* its first output in y */
    long multiple, phase, offset;
    double macro_step;
    int on_old_values, deferred, refreshed;
    const int *errors_logged;   /* error messages its logger has counted */
    bool *event, *terminate, *early;  /* FMI 3.0 doStep flags (the instance's own) */
    double *last_time;
    double step_time;           /* out: the time of its last doStep */
} Entry;

enum { COMPLETED = 0, FAILED_SET = 1, FAILED_GET = 2, FAILED_STEP = 3, STEP_FLAGS = 4,
       NON_FINITE = 5 };

typedef struct {
    Entry *entries;
    long n_entries;
    double *y;
    long n_y;
    const ptrdiff_t *checked;   /* positions checked for finite values; NULL: all of y */
    long n_checked;
    double t0, h;
    long k_begin, k_end;
    double *rows;               /* (k_end - k_begin) x n_y: y after each completed step */
    long *held;                 /* n_entries scratch slots */
    /* out: where it stopped */
    long k_stopped, entry_stopped;
    int status, errors_before;
} Plan;

/* A failed call: status worse than Warning, or an error logged during it. */
#define REFUSED(status, entry, before) ((status) > 1 || *(entry)->errors_logged != (before))

static int set_inputs(Plan *p, Entry *e, long index) {
    if (e->sources != NULL)
        for (size_t i = 0; i < e->in_size; i++) e->in_values[i] = p->y[e->sources[i]];
    if (e->in_size == 0) return 0;
    int before = *e->errors_logged;
    int status = e->fmi_version == 2
        ? ((Fmi2Transfer)e->set_real)(e->instance, e->in_vr, e->in_nvr, e->in_values)
        : ((Fmi3Transfer)e->set_real)(e->instance, e->in_vr, e->in_nvr, e->in_values,
                                      e->in_size);
    if (!REFUSED(status, e, before)) return 0;
    p->entry_stopped = index, p->status = status, p->errors_before = before;
    return FAILED_SET;
}

/* Get the outputs into out_values and, when that is not y itself, copy them into y. */
static int get_outputs(Plan *p, Entry *e, long index) {
    if (e->out_size == 0) return 0;
    int before = *e->errors_logged;
    int status = e->fmi_version == 2
        ? ((Fmi2Transfer)e->get_real)(e->instance, e->out_vr, e->out_nvr, e->out_values)
        : ((Fmi3Transfer)e->get_real)(e->instance, e->out_vr, e->out_nvr, e->out_values,
                                      e->out_size);
    if (REFUSED(status, e, before)) {
        p->entry_stopped = index, p->status = status, p->errors_before = before;
        return FAILED_GET;
    }
    if (e->out_values != p->y + e->where)
        memcpy(p->y + e->where, e->out_values, e->out_size * sizeof(double));
    return 0;
}

static int do_step(Plan *p, Entry *e, long index, double t) {
    e->step_time = t;
    int before = *e->errors_logged, status;
    if (e->fmi_version == 2) {
        status = ((Fmi2DoStep)e->do_step)(e->instance, t, e->macro_step, 1);
    } else {
        status = ((Fmi3DoStep)e->do_step)(e->instance, t, e->macro_step, true, e->event,
                                          e->terminate, e->early, e->last_time);
    }
    if (REFUSED(status, e, before)) {
        p->entry_stopped = index, p->status = status, p->errors_before = before;
        return FAILED_STEP;
    }
    if (e->fmi_version == 3 && (*e->terminate || *e->early || *e->event)) {
        p->entry_stopped = index;
        return STEP_FLAGS;
    }
    return 0;
}

static int publish(Plan *p, long *n_held) {
    for (long i = 0; i < *n_held; i++) {
        int stop = get_outputs(p, &p->entries[p->held[i]], p->held[i]);
        if (stop) return stop;
    }
    *n_held = 0;
    return 0;
}

static bool all_finite(const Plan *p) {
    if (p->checked == NULL) {
        for (long i = 0; i < p->n_y; i++)
            if (!isfinite(p->y[i])) return false;
    } else {
        for (long i = 0; i < p->n_checked; i++)
            if (!isfinite(p->y[p->checked[i]])) return false;
    }
    return true;
}

/* One base step k (Master._loop's body; see master.py's module docstring). */
static int base_step(Plan *p, long k) {
    long n_held = 0;
    int stop;
    double t = p->t0 + (double)k * p->h;
    for (long j = 0; j < p->n_entries; j++) {
        Entry *e = &p->entries[j];
        if ((k + e->phase) % e->multiple) {
            if (e->deferred && (k + 1) % e->multiple == 0) p->held[n_held++] = j;
            continue;
        }
        if (e->on_old_values) {  /* set the values at t_n, step */
            if ((stop = set_inputs(p, e, j)) || (stop = do_step(p, e, j, t))) return stop;
            if (!e->deferred) p->held[n_held++] = j;
            continue;
        }
        /* feedthrough: step from its sample, then take the next one */
        if (n_held && (stop = publish(p, &n_held))) return stop;
        double sample = p->t0 + (double)(k + e->offset) * p->h;
        if ((stop = do_step(p, e, j, sample)) || (stop = set_inputs(p, e, j)) ||
            (stop = get_outputs(p, e, j)))
            return stop;
    }
    if ((stop = publish(p, &n_held))) return stop;
    for (long j = 0; j < p->n_entries; j++) {  /* the refresh pass */
        Entry *e = &p->entries[j];
        if (!e->refreshed || e->deferred || (k + e->phase) % e->multiple) continue;
        if ((stop = set_inputs(p, e, j)) || (stop = get_outputs(p, e, j))) return stop;
    }
    return all_finite(p) ? COMPLETED : NON_FINITE;
}

static int run_plan(Plan *p) {
    for (long k = p->k_begin; k < p->k_end; k++) {
        int stop = base_step(p, k);
        if (stop) {
            p->k_stopped = k;
            return stop;
        }
        memcpy(p->rows + (k - p->k_begin) * p->n_y, p->y, (size_t)p->n_y * sizeof(double));
    }
    p->k_stopped = p->k_end;
    return COMPLETED;
}

static PyObject *step_block(PyObject *self, PyObject *address) {
    (void)self;
    Plan *plan = (Plan *)PyLong_AsVoidPtr(address);
    if (plan == NULL) return NULL;
    int stop;
    Py_BEGIN_ALLOW_THREADS
    stop = run_plan(plan);
    Py_END_ALLOW_THREADS
    return PyLong_FromLong(stop);
}

static PyMethodDef methods[] = {
    {"step_block", step_block, METH_O,
     "step_block(address): run the Plan at ``address`` (a ctypes Plan of\n"
     "orchestrator.core.compiled_loop); returns 0 when every step of it completed, else\n"
     "what stopped it (the Plan says where)."},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_stepping",
                                    "The master's fixed-step loop in C (stepping.c).", -1,
                                    methods, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__stepping(void) { return PyModule_Create(&module); }

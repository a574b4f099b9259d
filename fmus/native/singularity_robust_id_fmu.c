/*
 * Native FMU SingularityRobustID: the ports of fmus/singularity_robust_id_fmu.py mapped
 * onto the inverse kinematics to jerk level (components/native/closed_chain_mechanism.c,
 * following the assembly branch from the previous solution) and Ider's singularity-robust
 * inverse dynamics (inverse_dynamics.c): the desired motion of P in, the actuator forces
 * and their rates, the constraint forces, the singularity angle, the band flag, the
 * consistency residual, the condition number and every drive singularity's flag and
 * measure out; forces beyond force_limit an error in the Python build's words.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "block.h"
#include "closed_chain_ports.h"
#include "inverse_dynamics.h"
#include "SingularityRobustID_variables.h"

/* SINGULARITY_COUNT of closed_chain_ports. */
#define SINGULARITY_COUNT 2

/* The positions (block_index) of the outputs, found when the model is built (the same in
 * every process: a saved state holds them). */
typedef struct {
    int actuators[4], actuator_rates[4];  /* PORT_ACTUATORS and their rates */
    int forces[3], rates[3];              /* the mechanism's actuators and their rates */
    int lambda[2], singularity_angle, in_band, consistency_residual, condition_number;
    int singular[SINGULARITY_COUNT], measures[SINGULARITY_COUNT];
} Ports;

typedef struct {
    ClosedChainMechanism mechanism;
    /* The Newton guess (the solution of the last step) and the pending solution of the
     * last evaluation; has_guess 0: the mechanism's initial guess. */
    double guess[MECHANISM_MAX_JOINTS], solution[MECHANISM_MAX_JOINTS];
    int has_guess, has_solution;
    double phi, eps, force_limit;  /* the parameters the evaluation reads */
    int robust;                    /* mode = robust */
    Ports ports;
} Id;

/* DESIRED: the desired motion of P, x_d[1..2] to j_d[1..2]. */
static const char *const DESIRED[4] = {"x_d", "v_d", "a_d", "j_d"};
/* math.pi */
static const double PI = 3.141592653589793;

static void find_ports(Block *block, const MechanismKind *kind, Ports *ports) {
    char name[32];
    for (int k = 0; k < 4; k++) {
        ports->actuators[k] = block_index(block, PORT_ACTUATORS[k]);
        ports_rate_name(PORT_ACTUATORS[k], name);
        ports->actuator_rates[k] = block_index(block, name);
    }
    for (int k = 0; k < kind->actuators; k++) {
        ports->forces[k] = block_index(block, ports_actuator_names(kind)[k]);
        ports_rate_name(ports_actuator_names(kind)[k], name);
        ports->rates[k] = block_index(block, name);
    }
    ports->lambda[0] = block_index(block, "lambda[1]");
    ports->lambda[1] = block_index(block, "lambda[2]");
    ports->singularity_angle = block_index(block, "singularity_angle");
    ports->in_band = block_index(block, "in_band");
    ports->consistency_residual = block_index(block, "consistency_residual");
    ports->condition_number = block_index(block, "condition_number");
    for (int i = 0; i < SINGULARITY_COUNT; i++) {
        snprintf(name, sizeof name, "singular[%d]", i + 1);
        ports->singular[i] = block_index(block, name);
        snprintf(name, sizeof name, "singularity_measure[%d]", i + 1);
        ports->measures[i] = block_index(block, name);
    }
}

static int build(Block *block) {
    Id *id = block->state;
    id->has_guess = id->has_solution = 0;
    if (ports_build_mechanism(block, &id->mechanism) != 0) return -1;
    id->phi = block_value(block, "phi");
    id->eps = block_value(block, "eps");
    id->force_limit = block_value(block, "force_limit");
    id->robust = strcmp(block_text(block, "mode"), "robust") == 0;
    find_ports(block, id->mechanism.kind, &id->ports);
    return 0;
}

/* _task: the input vector ``name`` (finite_input), for the 2-RPR with the platform's
 * orientation phi (x_d) or 0 appended. */
static int task(Block *block, const Id *id, int level, double *x) {
    if (block_finite_vector(block, DESIRED[level], 2, x) != 0) return -1;
    if (id->mechanism.kind->actuators == 3) x[2] = level == 0 ? id->phi : 0.0;
    return 0;
}

/* Python's "%.6g" of a float: nan and inf without a sign of NaN. */
static void general(double value, char *out, size_t size) {
    if (isnan(value)) snprintf(out, size, "nan");
    else snprintf(out, size, "%.6g", value);
}

/* The InvalidValue of a force beyond force_limit (or a non-finite tau). */
static int force_error(Block *block, const MechanismKind *kind,
                       const InverseDynamicsResult *r, double limit) {
    int worst = 0;
    for (int k = 1; k < kind->actuators; k++)  /* max(forces, key=abs): the first largest */
        if (fabs(r->tau[k]) > fabs(r->tau[worst])) worst = k;
    const char *name = ports_actuator_names(kind)[worst];
    char force[40], where[256];
    general(r->tau[worst], force, sizeof force);
    size_t used = (size_t)snprintf(where, sizeof where, "at the drive singularity");
    int detected = 0;
    for (int i = 0; i < kind->singularity_count; i++) {
        if (!r->singular[i]) continue;
        used += (size_t)snprintf(where + used, sizeof where - used, "%s%s",
                                 detected++ ? " and " : " ", kind->singularity_conditions[i]);
    }
    if (detected && !r->in_band)
        snprintf(where + used, sizeof where - used, " (outside the band of the modified "
                 "equation)");
    return block_invalid(block, "actuator force %s = %s %s at t = %.6g s exceeds force_limit "
                         "= %g (singularity angle %.4g deg, consistency residual %.4g): the "
                         "trajectory violates the consistency condition %s", name, force,
                         name[0] == 'T' ? "N.m" : "N", block->time, limit,
                         r->singularity_angle * (180.0 / PI), r->consistency_residual, where);
}

static int compute_outputs(Block *block) {
    Id *id = block->state;
    const ClosedChainMechanism *m = &id->mechanism;
    const MechanismKind *kind = m->kind;
    const Ports *ports = &id->ports;
    double *values = block->values, x[4][3], motion[4][MECHANISM_MAX_JOINTS];
    char error[1024];
    for (int level = 0; level < 4; level++)
        if (task(block, id, level, x[level]) != 0) return -1;
    const double *const desired[4] = {x[0], x[1], x[2], x[3]};
    double *const solved[4] = {motion[0], motion[1], motion[2], motion[3]};
    if (mechanism_inverse_motion(m, desired, id->has_guess ? id->guess : NULL, solved,
                                 block_repr, error, sizeof error) != 0)
        return block_model_error(block, error);
    InverseDynamicsResult r;
    const double *const given[4] = {motion[0], motion[1], motion[2], motion[3]};
    inverse_dynamics(m, given, id->eps, id->robust, &r);
    double limit = id->force_limit;
    int bounded = 1;
    for (int i = 0; i < kind->joints; i++) bounded = bounded && isfinite(r.tau[i]);
    for (int k = 0; k < kind->actuators; k++) bounded = bounded && !(fabs(r.tau[k]) > limit);
    if (!bounded) return force_error(block, kind, &r, limit);
    memcpy(id->solution, motion[0], sizeof id->solution);  /* pending: a get changes no state */
    id->has_solution = 1;
    for (int k = 0; k < 4; k++) values[ports->actuators[k]] = values[ports->actuator_rates[k]] = 0.0;
    for (int k = 0; k < kind->actuators; k++) {
        values[ports->forces[k]] = r.tau[k];
        values[ports->rates[k]] = r.tau_dot[k];
    }
    values[ports->lambda[0]] = r.tau[kind->actuators];
    values[ports->lambda[1]] = r.tau[kind->actuators + 1];
    values[ports->singularity_angle] = r.singularity_angle;
    values[ports->in_band] = r.in_band ? 1.0 : 0.0;
    values[ports->consistency_residual] = r.consistency_residual;
    values[ports->condition_number] =  /* min(cond, 1e300): NaN stays */
        r.condition_number > 1e300 ? 1e300 : r.condition_number;
    for (int i = 0; i < SINGULARITY_COUNT; i++) {
        int measured = i < kind->singularity_count;
        values[ports->singular[i]] = measured && r.singular[i] ? 1.0 : 0.0;
        values[ports->measures[i]] = measured ? r.measures[i] : 0.0;
    }
    return 0;
}

/* Follow the branch of the motion, not of start values. */
static int stepped(Block *block) {
    Id *id = block->state;
    memcpy(id->guess, id->solution, sizeof id->guess);
    id->has_guess = id->has_solution;
    return 0;
}

/* memoryless = True: the outputs from the inputs and parameters alone. */
const Model MODEL = {build, compute_outputs, NULL, stepped, sizeof(Id), 0, 1};

/*
 * Native FMU ClosedChainPlant: the ports of fmus/closed_chain_plant_fmu.py (and
 * fmus/closed_chain_ports.py) mapped onto the closed-chain mechanisms
 * (components/native/closed_chain_mechanism.c) and their constrained forward dynamics
 * (constrained_dynamics.c): actuator forces in (held over a step, first-order hold with
 * their rates), joints, task pose and loop closure out; the divergence guard max_speed
 * and the stroke flag / error of the Python FMU.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "block.h"
#include "closed_chain_ports.h"
#include "constrained_dynamics.h"
#include "dense.h"
#include "ClosedChainPlant_variables.h"

/* The ports of closed_chain_ports (JOINT_UNITS), in their order. */
static const char *const JOINTS[] = {"theta1", "theta2", "theta3", "theta4", "zeta1", "zeta2"};
/* The task ports: the pose of P and its rate. */
static const char *const TASK[3][2] = {{"x_P", "v_xP"}, {"y_P", "v_yP"}, {"phi_P", "omega_P"}};

/* The positions (block_index) of the ports the step and the outputs read and write,
 * found when the plant is built (the same in every process: a saved state holds them). */
typedef struct {
    int actuators[4];              /* PORT_ACTUATORS */
    int forces[3], rates[3];       /* the mechanism's actuators and their rates */
    int joints[6], joint_rates[6]; /* JOINTS and their rates */
    int eta[MECHANISM_MAX_JOINTS], eta_d[MECHANISM_MAX_JOINTS];  /* the mechanism's */
    int task[3][2], closure_residual, det_a, singularity_angle, out_of_stroke;
} Ports;

typedef struct {
    ClosedChainMechanism mechanism;
    double eta[MECHANISM_MAX_JOINTS], eta_d[MECHANISM_MAX_JOINTS];
    double max_speed;            /* the parameters the step reads */
    int substeps, stroke_error;  /* stroke_error = on */
    Ports ports;
} Plant;

/* The plant of the block's state. A saved state holds its bytes, which may be
 * deserialized in another process: the mechanism's kind (a pointer) is taken anew from
 * the parameter mechanism, which the state holds too. */
static Plant *plant_of(Block *block) {
    Plant *plant = block->state;
    plant->mechanism.kind = mechanism_kind(block_text(block, "mechanism"));
    return plant;
}

static void find_ports(Block *block, const MechanismKind *kind, Ports *ports) {
    char name[PORTS_NAME_SIZE];
    for (int k = 0; k < 4; k++) ports->actuators[k] = block_index(block, PORT_ACTUATORS[k]);
    for (int k = 0; k < kind->actuators; k++) {
        ports->forces[k] = block_index(block, ports_actuator_names(kind)[k]);
        ports_rate_name(ports_actuator_names(kind)[k], name);
        ports->rates[k] = block_index(block, name);
    }
    for (int i = 0; i < 6; i++) {
        ports->joints[i] = block_index(block, JOINTS[i]);
        ports_rate_name(JOINTS[i], name);
        ports->joint_rates[i] = block_index(block, name);
    }
    for (int i = 0; i < kind->joints; i++) {
        ports->eta[i] = block_index(block, kind->joint_names[i]);
        ports_rate_name(kind->joint_names[i], name);
        ports->eta_d[i] = block_index(block, name);
    }
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 2; k++) ports->task[i][k] = block_index(block, TASK[i][k]);
    ports->closure_residual = block_index(block, "closure_residual");
    ports->det_a = block_index(block, "det_A");
    ports->singularity_angle = block_index(block, "singularity_angle");
    ports->out_of_stroke = block_index(block, "out_of_stroke");
}

static int build(Block *block) {
    Plant *plant = block->state;
    double x0[3];
    char error[1024];
    if (ports_build_mechanism(block, &plant->mechanism) != 0) return -1;
    block_vector(block, "x0", plant->mechanism.kind->actuators, x0);
    if (mechanism_inverse_kinematics(&plant->mechanism, x0, plant->eta, block_repr, error,
                                     sizeof error) != 0)
        return block_model_error(block, error);
    memset(plant->eta_d, 0, sizeof plant->eta_d);
    plant->substeps = (int)block_value(block, "substeps");
    plant->max_speed = block_value(block, "max_speed");
    plant->stroke_error = strcmp(block_text(block, "stroke_error"), "on") == 0;
    find_ports(block, plant->mechanism.kind, &plant->ports);
    return 0;
}

/* "{'T1': 1.0, 'F1': 2.0, 'F2': 3.0}": the actuator forces as the Python build prints them. */
static void forces_text(const MechanismKind *kind, const double *force, char *out,
                        size_t size) {
    size_t used = (size_t)snprintf(out, size, "{");
    for (int k = 0; k < kind->actuators && used < size; k++) {
        char value[40];
        block_repr(force[k], value, sizeof value);
        used += (size_t)snprintf(out + used, size - used, "%s'%s': %s", k ? ", " : "",
                                 ports_actuator_names(kind)[k], value);
    }
    if (used < size) snprintf(out + used, size - used, "}");
}

static int advance(Block *block, double t, double h) {
    Plant *plant = plant_of(block);
    const ClosedChainMechanism *m = &plant->mechanism;
    const MechanismKind *kind = m->kind;
    double force[3], rate[3], eta[MECHANISM_MAX_JOINTS], eta_d[MECHANISM_MAX_JOINTS];
    char forces[256];
    if (block_finite_at(block, plant->ports.forces, (size_t)kind->actuators, force) != 0 ||
            block_finite_at(block, plant->ports.rates, (size_t)kind->actuators, rate) != 0)
        return -1;
    memcpy(eta, plant->eta, sizeof eta);
    memcpy(eta_d, plant->eta_d, sizeof eta_d);
    if (constrained_step(m, eta, eta_d, h, force, rate, plant->substeps) != 0)
        return block_model_error(block, "LinAlgError: Singular matrix");
    int finite = 1;
    double fastest = 0.0, max_speed = plant->max_speed;
    for (int i = 0; i < kind->joints; i++) {
        finite = finite && isfinite(eta[i]) && isfinite(eta_d[i]);
        if (fabs(eta_d[i]) > fastest) fastest = fabs(eta_d[i]);
    }
    if (!finite || fastest > max_speed) {
        char rates[256];
        size_t used = (size_t)snprintf(rates, sizeof rates, "[");
        for (int i = 0; i < kind->joints && used < sizeof rates; i++) {
            char value[40];
            block_repr(rint(eta_d[i] * 1000.0) / 1000.0, value, sizeof value);  /* np.round */
            used += (size_t)snprintf(rates + used, sizeof rates - used, "%s%s", i ? ", " : "",
                                     value);
        }
        if (used < sizeof rates) snprintf(rates + used, sizeof rates - used, "]");
        forces_text(kind, force, forces, sizeof forces);
        return block_invalid(block, "the motion diverged in the step from t = %.6g s (joint "
                             "rates %s exceed max_speed = %g); actuator forces %s", t, rates,
                             max_speed, forces);
    }
    if (mechanism_stroke_violations(m, eta, NULL) > 0 && plant->stroke_error) {
        char legs[256];
        double lo, hi;
        size_t used = 0;
        legs[0] = '\0';
        for (int k = 0; k < kind->stroke_count; k++) {
            double q = eta[kind->stroke_joints[k]];
            mechanism_stroke(m, &lo, &hi);
            if (lo < q && q <= hi) continue;
            used += (size_t)snprintf(legs + used, sizeof legs - used, "%s%s = %.6g m",
                                     used ? ", " : "", kind->joint_names[kind->stroke_joints[k]],
                                     q);
        }
        mechanism_stroke(m, &lo, &hi);
        forces_text(kind, force, forces, sizeof forces);
        return block_invalid(block, "leg %s left its stroke %g < zeta <= %g m in the step from "
                             "t = %.6g s (stroke_error = on); actuator forces %s", legs, lo, hi,
                             t, forces);
    }
    memcpy(plant->eta, eta, sizeof eta);
    memcpy(plant->eta_d, eta_d, sizeof eta_d);
    return 0;
}

static int compute_outputs(Block *block) {
    const Plant *plant = plant_of(block);
    const ClosedChainMechanism *m = &plant->mechanism;
    const MechanismKind *kind = m->kind;
    const Ports *ports = &plant->ports;
    double *values = block->values, inputs[4], x[3] = {0.0}, v[3] = {0.0};
    double j[MECHANISM_MAX_JOINTS * MECHANISM_MAX_JOINTS], phi[MECHANISM_MAX_JOINTS];
    double residual = 0.0;
    if (block_finite_at(block, ports->actuators, 4, inputs) != 0) return -1;
    for (int i = 0; i < 6; i++) values[ports->joints[i]] = values[ports->joint_rates[i]] = 0.0;
    for (int i = 0; i < kind->joints; i++) {
        values[ports->eta[i]] = plant->eta[i];
        values[ports->eta_d[i]] = plant->eta_d[i];
    }
    mechanism_task(m, plant->eta, x);
    mechanism_jacobian(m, plant->eta, j);
    dense_multiply(kind->actuators, kind->joints, j, plant->eta_d, v);  /* Gamma_P eta_d */
    for (int i = 0; i < 3; i++) {
        values[ports->task[i][0]] = x[i];
        values[ports->task[i][1]] = v[i];
    }
    mechanism_closure(m, plant->eta, phi);
    for (int i = 0; i < kind->joints - kind->actuators; i++) {  /* np.max: NaN if any is */
        if (isnan(phi[i]) || isnan(residual)) residual = NAN;
        else if (fabs(phi[i]) > residual) residual = fabs(phi[i]);
    }
    values[ports->closure_residual] = residual;
    values[ports->det_a] = mechanism_det_a(m, plant->eta);
    values[ports->singularity_angle] = mechanism_singularity_angle(m, plant->eta);
    values[ports->out_of_stroke] = mechanism_stroke_violations(m, plant->eta, NULL) ? 1.0 : 0.0;
    return 0;
}

const Model MODEL = {build, compute_outputs, advance, NULL, sizeof(Plant), 0, 0};

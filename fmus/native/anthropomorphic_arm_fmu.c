/*
 * Native FMU AnthropomorphicArm: the ports of fmus/anthropomorphic_arm_fmu.py mapped onto
 * the arm's C twin (components/native/arm_model.c, arm_payload.c,
 * arm_inverse_kinematics.c, arm_integrator.c): joint torques and the contact force in,
 * joints, end-effector position and velocity and the Jacobian's condition number out;
 * the arm starts at rest with its wrist at x0 (elbow up), each step integrated with
 * ``substeps`` RK4 sub-steps (more when the static friction needs them).
 */
#include <stdio.h>

#include "block.h"
#include "arm_integrator.h"
#include "arm_inverse_kinematics.h"
#include "arm_payload.h"
#include "AnthropomorphicArm_variables.h"

typedef struct {
    ArmModel arm;
    double substep_limit;  /* arm_substep_limit(arm) */
    double q[3], q_dot[3];
} Plant;

static int build(Block *block) {
    Plant *plant = block->state;
    ArmParameters parameters;
    double com[3], inertia[3], theta[ARM_PAYLOAD_PARAMETERS], x0[3];
    char error[1024], message[1100];
    arm_model_default_parameters(&parameters);
    block_vector(block, "Dv", 3, parameters.Dv);
    block_vector(block, "Ds", 3, parameters.Ds);
    block_vector(block, "payload_com", 3, com);
    block_vector(block, "payload_inertia", 3, inertia);
    if (arm_payload_parameters(block_value(block, "payload_mass"), com, inertia, theta,
                               block_repr, error, sizeof error) != 0) {
        snprintf(message, sizeof message, "ValueError: %s", error);
        return block_model_error(block, message);
    }
    arm_model_make(&plant->arm, &parameters, theta);
    block_vector(block, "x0", 3, x0);
    if (arm_inverse_kinematics(&plant->arm, x0, 0.0, plant->q, block_repr, error,
                               sizeof error) != 0) {
        snprintf(message, sizeof message, "ValueError: parameter x0: %s", error);
        return block_model_error(block, message);
    }
    for (int i = 0; i < 3; i++) plant->q_dot[i] = 0.0;
    plant->substep_limit = arm_substep_limit(&plant->arm);
    return 0;
}

static int advance(Block *block, double t, double h) {
    Plant *plant = block->state;
    double tau[3], f[3];
    char error[1024];
    (void)t;
    if (block_finite_vector(block, "tau", 3, tau) != 0) return -1;
    if (block_finite_vector(block, "f_ext", 3, f) != 0) return -1;
    if (arm_step(&plant->arm, plant->substep_limit, plant->q, plant->q_dot, tau, f, h,
                 (int)block_value(block, "substeps"), block_repr, error, sizeof error) != 0)
        return block_model_error(block, error);
    return 0;
}

static int compute_outputs(Block *block) {
    const Plant *plant = block->state;
    double tau[3], f[3], x[3], v[3];
    if (block_finite_vector(block, "tau", 3, tau) != 0) return -1;
    if (block_finite_vector(block, "f_ext", 3, f) != 0) return -1;
    block_set_vector(block, "q", 3, plant->q);
    block_set_vector(block, "q_dot", 3, plant->q_dot);
    arm_model_forward_kinematics(&plant->arm, plant->q, x);
    block_set_vector(block, "x", 3, x);
    arm_model_end_effector_velocity(&plant->arm, plant->q, plant->q_dot, v);
    block_set_vector(block, "v", 3, v);
    block_set(block, "condition_number", arm_model_condition_number(&plant->arm, plant->q));
    return 0;
}

const Model MODEL = {build, compute_outputs, advance, NULL, sizeof(Plant), 0, 0};

/*
 * Native FMU PassivityForceController: the ports of fmus/passivity_force_controller_fmu.py
 * mapped onto the controller's C twin (components/native/force_control.c) on the nominal
 * arm's C twin (arm_model.c as its ForceControlArm, arm_force_control.c): one sample per
 * communication step, evaluated at t_n from the state after sample n-1 and the inputs
 * set last, committed by the step from t_n (commits_sample); the desired pose must be
 * reachable and regular (arm_inverse_kinematics.c). The payload model is payload_mode:
 * compensated (the payload below is known), uncompensated or adaptive (from zero).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "block.h"
#include "arm_force_control.h"
#include "arm_inverse_kinematics.h"
#include "arm_payload.h"
#include "checks.h"
#include "PassivityForceController_variables.h"

typedef struct {
    ArmModel links;             /* the nominal arm without its payload (its dynamics) */
    ForceController controller;
    ForceControlState state;    /* after the last committed sample */
    ForceControlState pending;  /* after the sample evaluated last */
} Controller;

/* INPUTS of the Python FMU but f_d: the vectors the sample reads, in its order. */
static const char *const INPUTS[] = {"q", "q_dot", "f", "x_d", "v_d", "a_d"};

static int build(Block *block) {
    Controller *c = block->state;
    ArmParameters parameters;
    double inertia[3], theta[ARM_PAYLOAD_PARAMETERS], normal[3];
    const double com[3] = {0.0, 0.0, 0.0};
    char error[1024], message[1100];
    block_vector(block, "payload_inertia", 3, inertia);
    if (arm_payload_parameters(block_value(block, "payload_mass"), com, inertia, theta,
                               block_repr, error, sizeof error) != 0) {
        snprintf(message, sizeof message, "ValueError: %s", error);
        return block_model_error(block, message);
    }
    const char *mode = block_text(block, "payload_mode");
    const int adaptive = strcmp(mode, "adaptive") == 0;
    block_vector(block, "n", 3, normal);
    if (force_control_make(&c->controller, block_value(block, "lambda1"),
                           block_value(block, "lambda2"), block_value(block, "kD"), normal,
                           block_value(block, "dT"), adaptive, block_value(block, "Gamma"),
                           block_value(block, "max_condition_number")) != 0) {
        char shown[160];
        checks_list(3, normal, block_repr, shown, sizeof shown);
        snprintf(message, sizeof message, "ValueError: plane normal n = %s is out of range: "
                 "its norm must be > %g", shown, CHECKS_NORM_TOLERANCE);
        return block_model_error(block, message);
    }
    arm_model_default_parameters(&parameters);
    arm_model_make(&c->links, &parameters, NULL);
    memset(&c->state, 0, sizeof c->state);
    if (strcmp(mode, "compensated") == 0) memcpy(c->state.theta_hat, theta, sizeof theta);
    c->pending = c->state;
    return 0;
}

static int compute_outputs(Block *block) {
    Controller *c = block->state;
    double values[6][3], q_d[3], fd;
    char error[1024], message[1100];
    for (int i = 0; i < 6; i++)
        if (block_finite_vector(block, INPUTS[i], 3, values[i]) != 0) return -1;
    /* the desired pose must be reachable (and not at a kinematic singularity) */
    if (arm_inverse_kinematics(&c->links, values[3], c->controller.max_condition_number, q_d,
                               block_repr, error, sizeof error) != 0)
        return block_invalid(block, "input x_d at t = %.6g s: %s", block->time, error);
    if (block_finite_inputs(block, (const char *const[]){"f_d"}, 1, &fd) != 0) return -1;
    ForceControlArm arm = arm_force_control(&c->links);
    ForceControlOutput output;
    if (force_control_evaluate(&c->controller, &arm, &c->state, values[0], values[1],
                               values[2], values[3], values[4], values[5], fd, &output,
                               &c->pending) != 0) {
        char q[160];
        checks_list(3, values[0], block_repr, q, sizeof q);
        snprintf(message, sizeof message, "ValueError: Jacobian condition number %g at q = "
                 "%s rad is out of range: the pose is (near) singular, the bound is %g",
                 output.condition_number, q, c->controller.max_condition_number);
        return block_model_error(block, message);
    }
    block_set_vector(block, "tau", 3, output.tau);
    block_set_vector(block, "e", 3, output.e);
    block_set_vector(block, "Dx", 3, output.Dx);
    block_set_vector(block, "Df", 3, output.Df);
    block_set_vector(block, "theta_hat", ARM_PAYLOAD_PARAMETERS, output.theta_hat);
    return 0;
}

static int advance(Block *block, double t, double h) {
    Controller *c = block->state;
    const double dT = block_value(block, "dT");
    (void)t;
    if (fabs(h - dT) > 1e-9 * dT)  /* fmus/block.py, check_sample_time */
        return block_invalid(block, "communication step h = %g s differs from the "
                             "controller sample time dT = %g s; set dT to the communication "
                             "step", h, dT);
    c->state = c->pending;  /* the sample at t is final */
    return 0;
}

const Model MODEL = {build, compute_outputs, advance, NULL, sizeof(Controller), 1, 0};

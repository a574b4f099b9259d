/* The C twin of components/force_control.py's PassivityForceController (see
 * force_control.h). */
#include <math.h>

#include "checks.h"
#include "dense.h"
#include "force_control.h"
#include "singular_values.h"

#define P FORCE_CONTROL_PAYLOAD_PARAMETERS

int force_control_make(ForceController *controller, double lambda1, double lambda2,
                       double kD, const double normal[3], double dT, int adaptive,
                       double Gamma, double max_condition_number) {
    if (checks_unit_vector(3, normal, controller->normal) != 0) return -1;
    controller->lambda1 = lambda1;
    controller->lambda2 = lambda2;
    controller->kD = kD;
    controller->dT = dT;
    controller->adaptive = adaptive;
    /* _gamma_matrix: inv(Gamma I), exactly 1 / Gamma on the diagonal */
    controller->gamma_inverse = adaptive ? 1.0 / Gamma : 0.0;
    controller->max_condition_number = max_condition_number;
    return 0;
}

/* y = A^T x for A (3 x 3). */
static void transposed_multiply(const double a[9], const double x[3], double y[3]) {
    double transposed[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) transposed[i * 3 + j] = a[j * 3 + i];
    dense_multiply(3, 3, transposed, x, y);
}

/* x = A^-1 b, A (3 x 3) kept. */
static int solve(const double a[9], const double b[3], double x[3]) {
    double lu[9];
    for (int i = 0; i < 9; i++) lu[i] = a[i];
    for (int i = 0; i < 3; i++) x[i] = b[i];
    return dense_solve(3, lu, x);
}

int force_control_evaluate(const ForceController *controller, const ForceControlArm *arm,
                           const ForceControlState *state, const double q[3],
                           const double q_dot[3], const double f[3], const double x_d[3],
                           const double x_d_dot[3], const double x_d_ddot[3], double fd,
                           ForceControlOutput *output, ForceControlState *next) {
    const void *model = arm->model;
    double J[9], J_dot[9];
    arm->jacobian(model, q, J);
    output->condition_number = condition_number(3, J);
    if (!(output->condition_number <= controller->max_condition_number)) return -1;
    arm->jacobian_rate(model, q, q_dot, J_dot);
    arm->forward_kinematics(model, q, output->x);
    dense_multiply(3, 3, J, q_dot, output->x_dot);

    const double *I = state->force_integral;
    double Dx_dot[3];
    for (int i = 0; i < 3; i++) {
        output->Dx[i] = output->x[i] - x_d[i];
        Dx_dot[i] = output->x_dot[i] - x_d_dot[i];
        output->Df[i] = f[i] - fd * controller->normal[i];
        /* r = x_d_dot - lambda1 Dx - lambda2 int(Df) dt (23) */
        output->r[i] = x_d_dot[i] - controller->lambda1 * output->Dx[i]
                       - controller->lambda2 * I[i];
        /* r_dot = x_d_ddot - lambda1 Dx_dot - lambda2 Df (24) */
        output->r_dot[i] = x_d_ddot[i] - controller->lambda1 * Dx_dot[i]
                           - controller->lambda2 * output->Df[i];
        output->e[i] = output->x_dot[i] - output->r[i];
    }
    /* q_r_dot = J^-1 r (10); q_r_ddot = J^-1 (r_dot - J_dot q_r_dot) */
    double J_dot_q_r_dot[3], b[3];
    if (solve(J, output->r, output->q_r_dot) != 0) return -1;
    dense_multiply(3, 3, J_dot, output->q_r_dot, J_dot_q_r_dot);
    for (int i = 0; i < 3; i++) b[i] = output->r_dot[i] - J_dot_q_r_dot[i];
    if (solve(J, b, output->q_r_ddot) != 0) return -1;
    for (int i = 0; i < 3; i++) output->s[i] = q_dot[i] - output->q_r_dot[i];

    /* tau = B0 q_r_ddot + C0 q_r_dot + g0 + Y theta_hat - J^T (kD e) + J^T f + d(q_r_dot) */
    const double *theta_hat = state->theta_hat;
    double Y[3 * P], B[9], C[9], g[3], friction[3];
    double B_q_r_ddot[3], C_q_r_dot[3], Y_theta[3], damping[3], J_T_damping[3], J_T_f[3];
    arm->payload_regressor(model, q, q_dot, output->q_r_dot, output->q_r_ddot, Y);
    arm->mass_matrix(model, q, B);
    arm->coriolis_matrix(model, q, q_dot, C);
    arm->gravity(model, q, g);
    dense_multiply(3, 3, B, output->q_r_ddot, B_q_r_ddot);
    dense_multiply(3, 3, C, output->q_r_dot, C_q_r_dot);
    dense_multiply(3, P, Y, theta_hat, Y_theta);
    for (int i = 0; i < 3; i++) damping[i] = controller->kD * output->e[i];
    transposed_multiply(J, damping, J_T_damping);
    transposed_multiply(J, f, J_T_f);
    arm->smooth_friction(model, output->q_r_dot, friction);
    for (int i = 0; i < 3; i++)
        output->tau[i] = B_q_r_ddot[i] + C_q_r_dot[i] + g[i] + Y_theta[i] - J_T_damping[i]
                         + J_T_f[i] + friction[i];

    /* the next sample's state: I + dT Df, theta_hat - dT Gamma^-1 Y^T s (22) */
    double Y_T[P * 3], Y_T_s[P];
    for (int j = 0; j < P; j++) {
        for (int i = 0; i < 3; i++) Y_T[j * 3 + i] = Y[i * P + j];
        output->theta_hat[j] = theta_hat[j];
    }
    if (controller->adaptive) dense_multiply(P, 3, Y_T, output->s, Y_T_s);
    for (int j = 0; j < P; j++)
        next->theta_hat[j] = controller->adaptive ?
            theta_hat[j] - controller->dT * (controller->gamma_inverse * Y_T_s[j]) : theta_hat[j];
    for (int i = 0; i < 3; i++) {
        output->force_integral[i] = I[i];
        next->force_integral[i] = I[i] + controller->dT * output->Df[i];
    }
    next->samples = state->samples + 1;
    return 0;
}

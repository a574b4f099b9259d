/* The arm as the force controller's ForceControlArm (see arm_force_control.h). */
#include "arm_force_control.h"

static void fc_forward_kinematics(const void *model, const double q[3], double x[3]) {
    arm_position(q, ((const ArmModel *)model)->k_position, x);
}

static void fc_jacobian(const void *model, const double q[3], double J[9]) {
    arm_jacobian(q, ((const ArmModel *)model)->k_jacobian, J);
}

static void fc_jacobian_rate(const void *model, const double q[3], const double q_dot[3],
                             double J_dot[9]) {
    arm_jacobian_rate(q, q_dot, ((const ArmModel *)model)->k_jacobian_rate, J_dot);
}

static void fc_mass_matrix(const void *model, const double q[3], double B[9]) {
    arm_mass_matrix(q, ((const ArmModel *)model)->k_mass_matrix, B);
}

static void fc_coriolis_matrix(const void *model, const double q[3], const double q_dot[3],
                               double C[9]) {
    arm_coriolis_matrix(q, q_dot, ((const ArmModel *)model)->k_coriolis_matrix, C);
}

static void fc_gravity(const void *model, const double q[3], double g[3]) {
    arm_gravity(q, ((const ArmModel *)model)->k_gravity, g);
}

static void fc_smooth_friction(const void *model, const double v[3], double d[3]) {
    arm_model_smooth_friction(model, v, d);
}

static void fc_payload_regressor(const void *model, const double q[3], const double q_dot[3],
                                 const double q_r_dot[3], const double q_r_ddot[3],
                                 double Y[3 * FORCE_CONTROL_PAYLOAD_PARAMETERS]) {
    arm_payload_regressor(q, q_dot, q_r_dot, q_r_ddot,
                          ((const ArmModel *)model)->k_payload_regressor, Y);
}

ForceControlArm arm_force_control(const ArmModel *arm) {
    ForceControlArm table = {arm, fc_forward_kinematics, fc_jacobian, fc_jacobian_rate,
                             fc_mass_matrix, fc_coriolis_matrix, fc_gravity,
                             fc_smooth_friction, fc_payload_regressor};
    return table;
}

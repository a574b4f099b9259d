/* The anthropomorphic arm (see arm_model.h). */
#include <math.h>
#include <string.h>

#include "arm_model.h"
#include "dense.h"
#include "singular_values.h"

/* parameters.py: KR16_UPPER_ARM, KR16_FOREARM [m]. */
#define UPPER_ARM 0.68
#define FOREARM 0.67

/* uniform_cylinder(mass, length, radius): (axial, transverse, transverse) [kg m^2]. */
static void uniform_cylinder(double mass, double length, double radius, double moments[3]) {
    double axial = mass * (radius * radius) / 2.0;
    double transverse = mass * (3.0 * (radius * radius) + length * length) / 12.0;
    moments[0] = axial;
    moments[1] = moments[2] = transverse;
}

void arm_model_default_parameters(ArmParameters *parameters) {
    double *l = parameters->links, column[3];
    memset(l, 0, sizeof parameters->links);
    l[0] = 0.2;                                /* d1 */
    l[1] = UPPER_ARM;                          /* a2 */
    l[2] = FOREARM;                            /* a3 */
    l[3] = 75.0, l[4] = 45.0, l[5] = 40.0;     /* m1, m2, m3 */
    uniform_cylinder(75.0, 0.45, 0.25, column);  /* _column_inertia: axis along z */
    l[6] = column[1], l[7] = column[2], l[8] = column[0];
    uniform_cylinder(45.0, UPPER_ARM, 0.10, l + 9);   /* I2: axis along x */
    uniform_cylinder(40.0, FOREARM, 0.08, l + 12);    /* I3 */
    l[18] = UPPER_ARM / 2;                     /* c2x (c1 = 0, c2y = c2z = 0) */
    l[21] = FOREARM / 2;                       /* c3x */
    l[24] = 9.81;                              /* gravity */
    static const double DV[3] = {10.0, 10.0, 5.0}, DS[3] = {15.0, 15.0, 8.0};
    memcpy(parameters->Dv, DV, sizeof DV);
    memcpy(parameters->Ds, DS, sizeof DS);
    parameters->stiction_velocity = 0.005;
}

void arm_model_make(ArmModel *arm, const ArmParameters *parameters, const double *theta) {
    memcpy(arm->p, parameters->links, sizeof parameters->links);
    for (int i = 0; i < ARM_PAYLOAD_PARAMETERS; i++)
        arm->p[ARM_LINK_PARAMETERS + i] = theta ? theta[i] : 0.0;
    memcpy(arm->dv, parameters->Dv, sizeof arm->dv);
    memcpy(arm->ds, parameters->Ds, sizeof arm->ds);
    arm->vs = parameters->stiction_velocity;
    arm_k_position(arm->p, arm->k_position);
    arm_k_jacobian(arm->p, arm->k_jacobian);
    arm_k_jacobian_rate(arm->p, arm->k_jacobian_rate);
    arm_k_mass_matrix(arm->p, arm->k_mass_matrix);
    arm_k_coriolis_matrix(arm->p, arm->k_coriolis_matrix);
    arm_k_gravity(arm->p, arm->k_gravity);
    arm_k_payload_regressor(arm->p, arm->k_payload_regressor);
    arm_k_dynamics_terms(arm->p, arm->k_dynamics_terms);
}

void arm_model_forward_kinematics(const ArmModel *arm, const double q[3], double x[3]) {
    arm_position(q, arm->k_position, x);
}

void arm_model_jacobian(const ArmModel *arm, const double q[3], double J[9]) {
    arm_jacobian(q, arm->k_jacobian, J);
}

void arm_model_end_effector_velocity(const ArmModel *arm, const double q[3],
                                     const double q_dot[3], double v[3]) {
    double J[9];
    arm_jacobian(q, arm->k_jacobian, J);
    dense_multiply(3, 3, J, q_dot, v);
}

double arm_model_condition_number(const ArmModel *arm, const double q[3]) {
    double J[9];
    arm_jacobian(q, arm->k_jacobian, J);
    return condition_number(3, J);
}

void arm_model_smooth_friction(const ArmModel *arm, const double q_dot[3], double d[3]) {
    for (int i = 0; i < 3; i++)
        d[i] = arm->dv[i] * q_dot[i] + arm->ds[i] * tanh(q_dot[i] / arm->vs);
}

void arm_model_mass_matrix(const ArmModel *arm, const double q[3], double B[9]) {
    arm_mass_matrix(q, arm->k_mass_matrix, B);
}

void arm_model_acceleration(const ArmModel *arm, const double q[3], const double qd[3],
                            const double tau[3], const double f[3], double a[3]) {
    double t[ARM_DYNAMICS_TERMS_SIZE], d[3];
    arm_dynamics_terms(q, qd, arm->k_dynamics_terms, t);
    const double b11 = t[0], b12 = t[1], b13 = t[2], b22 = t[3], b23 = t[4], b33 = t[5];
    const double h1 = t[6], h2 = t[7], h3 = t[8];
    const double j11 = t[9], j12 = t[10], j13 = t[11], j21 = t[12], j22 = t[13],
                 j23 = t[14], j31 = t[15], j32 = t[16], j33 = t[17];
    arm_model_smooth_friction(arm, qd, d);
    const double f1 = f[0], f2 = f[1], f3 = f[2];
    const double r1 = tau[0] - h1 - d[0] - (j11 * f1 + j21 * f2 + j31 * f3);
    const double r2 = tau[1] - h2 - d[1] - (j12 * f1 + j22 * f2 + j32 * f3);
    const double r3 = tau[2] - h3 - d[2] - (j13 * f1 + j23 * f2 + j33 * f3);
    /* Symmetric 3 x 3 solve by the adjugate (B is SPD and well conditioned). */
    const double A11 = b22 * b33 - b23 * b23;
    const double A12 = b13 * b23 - b12 * b33;
    const double A13 = b12 * b23 - b13 * b22;
    const double A22 = b11 * b33 - b13 * b13;
    const double A23 = b12 * b13 - b11 * b23;
    const double A33 = b11 * b22 - b12 * b12;
    const double inv_det = 1.0 / (b11 * A11 + b12 * A12 + b13 * A13);
    a[0] = (A11 * r1 + A12 * r2 + A13 * r3) * inv_det;
    a[1] = (A12 * r1 + A22 * r2 + A23 * r3) * inv_det;
    a[2] = (A13 * r1 + A23 * r2 + A33 * r3) * inv_det;
}

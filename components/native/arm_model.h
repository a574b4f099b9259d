/*
 * The 3-DOF anthropomorphic arm (Siciliano and Villani 1996, section 2): the C twin of
 * components/arm/model.py's AnthropomorphicArm for the FMUs (fmus/native/
 * anthropomorphic_arm_fmu.c, passivity_force_controller_fmu.c), in joint space
 *
 *     B(q) q_dd + C(q, q_d) q_d + d(q_d) + g(q) = tau - J(q)^T f_ext,
 *
 * with the integrator's regularised friction d = Dv q_d + Ds tanh(q_d / v_s). B, C, g,
 * J, J_dot, the payload regressor and the forward-dynamics terms are the sympy-generated
 * functions of arm_generated.c (the twins of arm_generated.py, with the same lumped
 * parameters k); what is written here is the rest of model.py, in its order of
 * operations: the data, the friction, the 3 x 3 adjugate solve of _acceleration and the
 * Jacobian's condition number. Parameter data: ArmParameters (components/arm/
 * parameters.py) and the payload's 10 parameters (arm_payload.h).
 */
#ifndef MCOSIM_ARM_MODEL_H
#define MCOSIM_ARM_MODEL_H

#include "arm_generated.h"

/* The link parameters (ArmParameters.link_tuple) come first in arm_parameter_names, the
 * payload's 10 (Payload.parameters) after them. */
#define ARM_LINK_PARAMETERS 25
#define ARM_PAYLOAD_PARAMETERS 10

/* ArmParameters(): the KR 16-class data set of parameters.py. */
typedef struct {
    double links[ARM_LINK_PARAMETERS];  /* link_tuple(), the order of arm_parameter_names */
    double Dv[3], Ds[3];                /* viscous [N m s/rad] and static [N m] friction */
    double stiction_velocity;           /* v_s [rad/s] */
} ArmParameters;

/* AnthropomorphicArm(parameters, payload): the parameter tuple and the lumped parameters
 * of every generated function (constants(p)). */
typedef struct {
    double p[ARM_PARAMETER_COUNT];
    double dv[3], ds[3], vs;
    double k_position[ARM_K_POSITION_SIZE], k_jacobian[ARM_K_JACOBIAN_SIZE];
    double k_jacobian_rate[ARM_K_JACOBIAN_RATE_SIZE], k_mass_matrix[ARM_K_MASS_MATRIX_SIZE];
    double k_coriolis_matrix[ARM_K_CORIOLIS_MATRIX_SIZE], k_gravity[ARM_K_GRAVITY_SIZE];
    double k_payload_regressor[ARM_K_PAYLOAD_REGRESSOR_SIZE];
    double k_dynamics_terms[ARM_K_DYNAMICS_TERMS_SIZE];
} ArmModel;

/* The defaults of ArmParameters (uniform_cylinder's moments computed as parameters.py
 * does). */
void arm_model_default_parameters(ArmParameters *parameters);

/* The arm of the (valid) parameters with the payload's parameters theta (NULL: no
 * payload, zeros). */
void arm_model_make(ArmModel *arm, const ArmParameters *parameters, const double *theta);

/* forward_kinematics: the wrist point x (3) [m]. */
void arm_model_forward_kinematics(const ArmModel *arm, const double q[3], double x[3]);
/* jacobian: J (3 x 3, row-major) with x_dot = J q_dot. */
void arm_model_jacobian(const ArmModel *arm, const double q[3], double J[9]);
/* end_effector_velocity: J(q) q_dot. */
void arm_model_end_effector_velocity(const ArmModel *arm, const double q[3],
                                     const double q_dot[3], double v[3]);
/* condition_number: the 2-norm condition number of J(q), inf at a singularity. */
double arm_model_condition_number(const ArmModel *arm, const double q[3]);
/* smooth_friction: Dv q_dot + Ds tanh(q_dot / v_s) [N m]. */
void arm_model_smooth_friction(const ArmModel *arm, const double q_dot[3], double d[3]);
/* mass_matrix: B(q) (3 x 3) of the links and the payload. */
void arm_model_mass_matrix(const ArmModel *arm, const double q[3], double B[9]);
/* _acceleration(q, qd, tau, f, smooth=True): q_dd of B q_dd = tau - h - d - J^T f with
 * h = C qd + g, by the adjugate of B (the integrator's fast path). */
void arm_model_acceleration(const ArmModel *arm, const double q[3], const double qd[3],
                            const double tau[3], const double f[3], double a[3]);

#endif

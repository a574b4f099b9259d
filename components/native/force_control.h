/*
 * Passivity-based parallel force/position controller (Siciliano & Villani 1996): the C
 * twin of components/force_control.py's PassivityForceController in the configuration of
 * the FMU (fmus/passivity_force_controller_fmu.py): friction compensated at the reference
 * velocity with the arm's smooth static friction (friction="reference",
 * static_friction="smooth"), a scalar adaptation gain Gamma I, the same equations in the
 * same order of operations.
 *
 * The arm is the controller's argument, as in Python (arm_nominal): ForceControlArm holds
 * the functions of components.arm.AnthropomorphicArm it calls, which the arm's own C twin
 * provides (they are sympy-generated in components/arm/arm_generated.py: they are not
 * written here).
 */
#ifndef MCOSIM_FORCE_CONTROL_H
#define MCOSIM_FORCE_CONTROL_H

#define FORCE_CONTROL_PAYLOAD_PARAMETERS 10  /* N_PAYLOAD_PARAMETERS */

/* The arm as the controller sees it; matrices row-major. The dynamics (B, C, g and the
 * friction) are those of the links alone (AnthropomorphicArm.without_payload()), the
 * payload enters through the regressor Y. */
typedef struct {
    const void *model;  /* the arm's data, passed to every function */
    /* forward_kinematics(q): the wrist point x (3) */
    void (*forward_kinematics)(const void *model, const double q[3], double x[3]);
    /* jacobian(q): J (3 x 3), x_dot = J q_dot */
    void (*jacobian)(const void *model, const double q[3], double J[9]);
    /* jacobian_rate(q, q_dot): J_dot (3 x 3) */
    void (*jacobian_rate)(const void *model, const double q[3], const double q_dot[3],
                          double J_dot[9]);
    /* mass_matrix(q): B0 (3 x 3) */
    void (*mass_matrix)(const void *model, const double q[3], double B[9]);
    /* coriolis_matrix(q, q_dot): C0 (3 x 3), Christoffel symbols of B0 */
    void (*coriolis_matrix)(const void *model, const double q[3], const double q_dot[3],
                            double C[9]);
    /* gravity(q): g0 (3) */
    void (*gravity)(const void *model, const double q[3], double g[3]);
    /* smooth_friction(v): Dv v + Ds tanh(v / v_s) (3) */
    void (*smooth_friction)(const void *model, const double v[3], double d[3]);
    /* payload_regressor(q, q_dot, q_r_dot, q_r_ddot): Y (3 x 10) */
    void (*payload_regressor)(const void *model, const double q[3], const double q_dot[3],
                              const double q_r_dot[3], const double q_r_ddot[3],
                              double Y[3 * FORCE_CONTROL_PAYLOAD_PARAMETERS]);
} ForceControlArm;

typedef struct {
    double lambda1, lambda2, kD;  /* gains [1/s], [1/kg], [kg/s] */
    double normal[3];             /* n, normalised */
    double dT;                    /* sampling time [s] */
    int adaptive;                 /* payload_mode "adaptive": theta_hat follows eq. (22) */
    double gamma_inverse;         /* the diagonal of Gamma^-1 (adaptive only) */
    double max_condition_number;  /* poses with cond(J) above it are refused */
} ForceController;

/* ControllerState: int(Df) dt up to the next sample, the payload estimate it uses. */
typedef struct {
    double force_integral[3];
    double theta_hat[FORCE_CONTROL_PAYLOAD_PARAMETERS];
    long samples;  /* committed samples */
} ForceControlState;

/* ControllerOutput: one sample. */
typedef struct {
    double tau[3], e[3], theta_hat[FORCE_CONTROL_PAYLOAD_PARAMETERS], Dx[3], Df[3];
    double r[3], r_dot[3], s[3], q_r_dot[3], q_r_ddot[3], x[3], x_dot[3];
    double force_integral[3];
    double condition_number;
} ForceControlOutput;


/* The controller of the gains (already in range: the FMU's parameter ranges); Gamma is
 * used when adaptive. 0, or -1 when |normal| <= CHECKS_NORM_TOLERANCE. */
int force_control_make(ForceController *controller, double lambda1, double lambda2,
                       double kD, const double normal[3], double dT, int adaptive,
                       double Gamma, double max_condition_number);

/* PassivityForceController.evaluate: the sample of the measurements q, q_dot, f, the
 * desired motion x_d, x_d_dot, x_d_ddot and force fd along n, from ``state`` (which it
 * does not change), into ``output`` and the next state ``next`` (commit = copy it).
 * 0, or -1 when cond(J(q)) exceeds the bound (output->condition_number says how much; the
 * rest of output and next are then undefined) or J(q) is exactly singular. */
int force_control_evaluate(const ForceController *controller, const ForceControlArm *arm,
                           const ForceControlState *state, const double q[3],
                           const double q_dot[3], const double f[3], const double x_d[3],
                           const double x_d_dot[3], const double x_d_ddot[3], double fd,
                           ForceControlOutput *output, ForceControlState *next);

#endif

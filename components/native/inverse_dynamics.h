/*
 * Singularity-robust inverse dynamics of the closed-chain mechanisms (Ider, eqs. 8, 17,
 * 22): the C twin of components/closed_chain/inverse_dynamics.py (inverse_dynamics
 * without the snap eta_dddd, as the FMU SingularityRobustID calls it). With
 * tau = [T; lambda] and A^T = [Z^T G^T]:
 *
 *     A^T tau = M eta_dd + R                                            (8)
 *
 * and inside the band |singularity angle| <= eps (robust mode) row k = dependent_row of
 * (8) replaced by the modified equation B tau = Q (eqs. 17, 48-49),
 * B = c_dot^T A^T + c^T A_dot^T, Q = c_dot^T (M eta_dd + R) + c^T (M_dot eta_dd +
 * M eta_ddd + R_dot), scaled to the norm of the row it replaces: the full-rank system
 * (22). The force rates: outside the band the derivative of (8), inside the derivative of
 * (22), its second rates of M, R and c central differences along the Taylor expansion of
 * the motion (the Python's RELATIVE_TIME_STEP), the snap taken as zero.
 */
#ifndef MCOSIM_INVERSE_DYNAMICS_H
#define MCOSIM_INVERSE_DYNAMICS_H

#include "closed_chain_mechanism.h"

/* InverseDynamicsResult: tau = [T; lambda] and its rate (NaN where (8) or (22) is
 * exactly singular, with an infinite condition number). */
typedef struct {
    double tau[MECHANISM_MAX_JOINTS], tau_dot[MECHANISM_MAX_JOINTS];
    double singularity_angle;
    int in_band;
    double consistency_residual;   /* c^T (M eta_dd + R) (eq. 46) */
    double condition_number;       /* of the solved matrix (numpy.linalg.cond) */
    double measures[2];            /* drive_singularity_measures */
    int singular[2];               /* |mu_i| <= sin(min(eps, pi/2)) */
} InverseDynamicsResult;

/* inverse_dynamics(mech, *motion, eps, mode) for motion = eta, eta_d, eta_dd, eta_ddd;
 * robust: mode "robust" (1) or "plain" (0). */
void inverse_dynamics(const ClosedChainMechanism *m, const double *const motion[4], double eps,
                      int robust, InverseDynamicsResult *result);

#endif

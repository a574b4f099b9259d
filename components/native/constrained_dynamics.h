/*
 * Constrained forward dynamics of a closed-chain mechanism under given actuator forces:
 * the C twin of components/closed_chain/forward_dynamics.py (ConstrainedDynamics), the
 * index-1 DAE
 *
 *     [ M   -G^T ] [ eta_dd ]   [ Z^T T - R    ]
 *     [ G    0   ] [ lambda ] = [ -G_dot eta_d ]
 *
 * integrated with the classical RK4, each substep followed by the projection onto
 * Phi = 0, G eta_d = 0 in the kinetic-energy metric W = M^-1.
 */
#ifndef MCOSIM_CONSTRAINED_DYNAMICS_H
#define MCOSIM_CONSTRAINED_DYNAMICS_H

#include "closed_chain_mechanism.h"

/* ConstrainedDynamics defaults: position_tolerance [m], max_projection_iterations. */
#define CONSTRAINED_POSITION_TOLERANCE 1e-13
#define CONSTRAINED_PROJECTION_ITERATIONS 10

/* accelerations: eta_dd (and lambda, if not NULL) of the index-1 system under the forces
 * T; 0, or -1 for a singular matrix (numpy's LinAlgError). */
int constrained_accelerations(const ClosedChainMechanism *m, const double *eta,
                              const double *eta_d, const double *force, double *eta_dd,
                              double *lambda);

/* project: (eta, eta_d) onto Phi = 0, G eta_d = 0, in place; 0, or -1 (singular). */
int constrained_project(const ClosedChainMechanism *m, double *eta, double *eta_d);

/* step: (eta, eta_d) from t to t + h, in place, under the force force + rate (tau - t),
 * in substeps RK4 steps each followed by the projection; 0, or -1 (singular). */
int constrained_step(const ClosedChainMechanism *m, double *eta, double *eta_d, double h,
                     const double *force, const double *rate, int substeps);

#endif

/*
 * The anthropomorphic arm's fixed-step integrator: AnthropomorphicArm.step, _rk4 and
 * substep_limit (components/arm/model.py): classical RK4 sub-steps on the regularised-
 * friction model, as many as the static friction's stability bound needs, with the
 * Python's messages.
 */
#ifndef MCOSIM_ARM_INTEGRATOR_H
#define MCOSIM_ARM_INTEGRATOR_H

#include <stddef.h>

#include "arm_model.h"
#include "checks.h"

/* Stability limit of classical RK4 on the negative real axis (RK4_REAL_STABILITY). */
#define ARM_RK4_REAL_STABILITY 2.785
/* RK4 sub-steps per step at most (MAX_SUBSTEPS). */
#define ARM_MAX_SUBSTEPS 10000

/* substep_limit: 0.8 min_q max_stable_substep(q) over a 10-degree grid of (q2, q3) [s]
 * (inf for a frictionless arm). The eigenvalues of the symmetric positive (semi)definite
 * 3 x 3 matrices are their singular values (singular_values.h). */
double arm_substep_limit(const ArmModel *arm);

/* step(q, q_dot, tau, f_ext, h, substeps) of finite values, h > 0, substeps >= 1, with
 * ``limit`` = arm_substep_limit(arm): q and q_dot advanced in place; 0, or -1 with the
 * message of the error step raises, its class name first ("ValueError: " when the step
 * needs more than ARM_MAX_SUBSTEPS, "FloatingPointError: " when the state stops being
 * finite; q and q_dot are then kept). */
int arm_step(const ArmModel *arm, double limit, double q[3], double q_dot[3],
             const double tau[3], const double f[3], double h, int substeps, Repr repr,
             char *error, size_t size);

#endif

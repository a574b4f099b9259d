/* The anthropomorphic arm's integrator (see arm_integrator.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "arm_integrator.h"
#include "dense.h"
#include "singular_values.h"

/* math.pi / 180 as numpy.radians multiplies by it */
static const double DEGREE = 3.141592653589793 / 180.0;

double arm_substep_limit(const ArmModel *arm) {
    double damping[3], scale[3];
    int frictional = 1;
    for (int i = 0; i < 3; i++) {
        damping[i] = arm->dv[i] + arm->ds[i] / arm->vs;
        frictional = frictional && damping[i] > 0.0;
    }
    double lowest = INFINITY, highest = -INFINITY;
    for (int i = 0; i < 3; i++) scale[i] = frictional ? 1.0 / sqrt(damping[i]) : sqrt(damping[i]);
    for (int a = 0; a < 36; a++) {
        for (int b = 0; b < 36; b++) {
            const double q[3] = {0.0, (-180.0 + 10.0 * a) * DEGREE, (-180.0 + 10.0 * b) * DEGREE};
            double B[9], scaled[9], sigma[3];
            arm_model_mass_matrix(arm, q, B);
            if (frictional) {  /* lambda_max(B^-1 D) = 1 / lambda_min(D^-1/2 B D^-1/2) */
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++)
                        scaled[3 * i + j] = B[3 * i + j] * scale[i] * scale[j];
                singular_values(3, scaled, sigma);
                if (sigma[2] < lowest) lowest = sigma[2];
            } else {  /* a frictionless joint: lambda_max(D^1/2 B^-1 D^1/2) */
                for (int j = 0; j < 3; j++) {
                    double lu[9], column[3] = {0.0, 0.0, 0.0};
                    memcpy(lu, B, sizeof lu);
                    column[j] = 1.0;
                    dense_solve(3, lu, column);
                    for (int i = 0; i < 3; i++) scaled[3 * i + j] = column[i] * scale[i] * scale[j];
                }
                singular_values(3, scaled, sigma);
                if (sigma[0] > highest) highest = sigma[0];
            }
        }
    }
    const double rate = frictional ? 1.0 / lowest : highest;
    return rate > 0.0 ? 0.8 * ARM_RK4_REAL_STABILITY / rate : INFINITY;
}

/* _rk4: ``substeps`` classical RK4 steps of dt on the state s = (q, q_dot). */
static void rk4(const ArmModel *arm, double s[6], const double tau[3], const double f[3],
                double dt, int substeps) {
    const double half = 0.5 * dt, sixth = dt / 6.0;
    double *q = s, *v = s + 3;
    for (int n = 0; n < substeps; n++) {
        double a1[3], a2[3], a3[3], a4[3], qa[3], va[3], qb[3], vb[3], qc[3], vc[3];
        arm_model_acceleration(arm, q, v, tau, f, a1);
        for (int i = 0; i < 3; i++) qa[i] = q[i] + half * v[i], va[i] = v[i] + half * a1[i];
        arm_model_acceleration(arm, qa, va, tau, f, a2);
        for (int i = 0; i < 3; i++) qb[i] = q[i] + half * va[i], vb[i] = v[i] + half * a2[i];
        arm_model_acceleration(arm, qb, vb, tau, f, a3);
        for (int i = 0; i < 3; i++) qc[i] = q[i] + dt * vb[i], vc[i] = v[i] + dt * a3[i];
        arm_model_acceleration(arm, qc, vc, tau, f, a4);
        for (int i = 0; i < 3; i++) q[i] += sixth * (v[i] + 2.0 * (va[i] + vb[i]) + vc[i]);
        for (int i = 0; i < 3; i++) v[i] += sixth * (a1[i] + 2.0 * (a2[i] + a3[i]) + a4[i]);
    }
}

int arm_step(const ArmModel *arm, double limit, double q[3], double q_dot[3],
             const double tau[3], const double f[3], double h, int substeps, Repr repr,
             char *error, size_t size) {
    if (h > substeps * limit) {
        if (h > ARM_MAX_SUBSTEPS * limit) {
            char dv[160], ds[160];
            checks_list(3, arm->dv, repr, dv, sizeof dv);
            checks_list(3, arm->ds, repr, ds, sizeof ds);
            snprintf(error, size, "ValueError: the joint friction (viscous Dv = %s, static "
                     "Ds = %s) needs %.0f RK4 sub-steps for a step of %g s (at most %d): "
                     "lower Ds or Dv or the step", dv, ds, ceil(h / limit), h,
                     ARM_MAX_SUBSTEPS);
            return -1;
        }
        substeps = (int)ceil(h / limit);
    }
    double s[6] = {q[0], q[1], q[2], q_dot[0], q_dot[1], q_dot[2]};
    rk4(arm, s, tau, f, h / substeps, substeps);
    int finite = 1;
    for (int i = 0; i < 6; i++) finite = finite && isfinite(s[i]);
    if (!finite) {
        char from_q[160], from_v[160], torques[160], force[160];
        checks_list(3, q, repr, from_q, sizeof from_q);
        checks_list(3, q_dot, repr, from_v, sizeof from_v);
        checks_list(3, tau, repr, torques, sizeof torques);
        checks_list(3, f, repr, force, sizeof force);
        snprintf(error, size, "FloatingPointError: arm state is not finite after a step of "
                 "%g s in %d substeps from q = %s, q_dot = %s with tau = %s, f_ext = %s", h,
                 substeps, from_q, from_v, torques, force);
        return -1;
    }
    memcpy(q, s, 3 * sizeof *q);
    memcpy(q_dot, s + 3, 3 * sizeof *q_dot);
    return 0;
}

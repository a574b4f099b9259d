/* Inverse kinematics of the anthropomorphic arm (see arm_inverse_kinematics.h). */
#include <math.h>
#include <stdio.h>

#include "arm_inverse_kinematics.h"
#include "python_hypot.h"

/* math.pi */
static const double PI = 3.141592653589793;

/* _wrap: the angle in (-pi, pi] (math.remainder, then -pi to pi). */
static double wrap(double angle) {
    double wrapped = remainder(angle, 2.0 * PI);
    return wrapped == -PI ? PI : wrapped;
}

int arm_inverse_kinematics(const ArmModel *arm, const double x[3], double max_condition,
                           double q[3], Repr repr, char *error, size_t size) {
    const double px = x[0], py = x[1], pz = x[2];
    const double d1 = arm->p[0], a2 = arm->p[1], a3 = arm->p[2];
    char point[160];  /* x as the messages show it, written for an error only */
    double rho = python_hypot(px, py);
    if (rho <= 1e-9 * (a2 + a3)) {
        checks_list(3, x, repr, point, sizeof point);
        snprintf(error, size, "x = %s m is on the joint-1 axis (shoulder singularity: q1 is "
                 "undefined)", point);
        return -1;
    }
    const double q1 = atan2(py, px);
    const double zs = pz - d1;
    const double distance = python_hypot(rho, zs);
    const double cos3 = (distance * distance - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
    if (fabs(cos3) > 1.0 + 1e-12) {
        checks_list(3, x, repr, point, sizeof point);
        snprintf(error, size, "x = %s m is out of reach: its distance from the shoulder "
                 "(0, 0, %g) is %.6g m, the reachable range is [%.6g, %.6g] m", point, d1,
                 distance, fabs(a2 - a3), a2 + a3);
        return -1;
    }
    /* elbow "up": of the two elbows (q3 = +-acos), the one with the higher elbow, the
     * first if equal */
    double best_height = 0.0, best_q2 = 0.0, best_q3 = 0.0;
    for (int k = 0; k < 2; k++) {
        const double sign = k == 0 ? 1.0 : -1.0;
        const double q3 = sign * acos(fmax(-1.0, fmin(1.0, cos3)));
        const double q2 = atan2(zs, rho) - atan2(a3 * sin(q3), a2 + a3 * cos(q3));
        const double elbow_height = sin(q2);
        if (k == 0 || elbow_height > best_height)
            best_height = elbow_height, best_q2 = q2, best_q3 = q3;
    }
    q[0] = wrap(q1), q[1] = wrap(best_q2), q[2] = wrap(best_q3);
    if (max_condition > 0.0) {
        const double kappa = arm_model_condition_number(arm, q);
        if (!(kappa <= max_condition)) {
            checks_list(3, x, repr, point, sizeof point);
            snprintf(error, size, "x = %s m is too close to a kinematic singularity: the "
                     "Jacobian condition number there is %.4g, the bound is %g", point, kappa,
                     max_condition);
            return -1;
        }
    }
    return 0;
}

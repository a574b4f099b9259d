/* The arm's payload (see arm_payload.h). */
#include <stdio.h>

#include "arm_payload.h"

int arm_principal_moments(const double moments[3], const char *label, Repr repr,
                          char *error, size_t size) {
    double total = 0.0;
    for (int i = 0; i < 3; i++) total += moments[i];
    for (int i = 0; i < 3; i++) {
        double value = moments[i];
        if (value > total - value + 1e-12 * (total > 1.0 ? total : 1.0)) {
            char shown[40], rest[40];
            repr(value, shown, sizeof shown);
            repr(total - value, rest, sizeof rest);
            snprintf(error, size, "%s[%d] = %s kg m^2 is out of range: a principal moment "
                     "must not exceed the sum of the other two (%s)", label, i, shown, rest);
            return -1;
        }
    }
    return 0;
}

int arm_payload_parameters(double mass, const double com[3], const double inertia[3],
                           double theta[10], Repr repr, char *error, size_t size) {
    if (arm_principal_moments(inertia, "Payload.inertia", repr, error, size) != 0) return -1;
    const double m = mass, *c = com;
    /* I_O = diag(inertia) + m (c.c 1 - c c^T) */
    const double cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    theta[0] = m;
    theta[1] = m * c[0], theta[2] = m * c[1], theta[3] = m * c[2];
    theta[4] = inertia[0] + m * (cc - c[0] * c[0]);
    theta[5] = 0.0 + m * (0.0 - c[0] * c[1]);
    theta[6] = 0.0 + m * (0.0 - c[0] * c[2]);
    theta[7] = inertia[1] + m * (cc - c[1] * c[1]);
    theta[8] = 0.0 + m * (0.0 - c[1] * c[2]);
    theta[9] = inertia[2] + m * (cc - c[2] * c[2]);
    return 0;
}

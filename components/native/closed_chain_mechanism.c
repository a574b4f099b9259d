/* Closed-chain mechanisms (see closed_chain_mechanism.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "closed_chain_mechanism.h"
#include "dense.h"
#include "five_bar_generated.h"
#include "two_rpr_generated.h"

static const char *const TWO_RPR_FIELDS[] = {
    "a", "b", "c", "alpha", "m1", "m2", "m3", "m4", "m5", "I1", "I2", "I3", "I4", "I5",
    "g1", "g2", "g3", "g4", "g5", "beta", "gravity", "zeta_min", "zeta_max"};
enum { ZETA_MIN = TWO_RPR_PARAMETER_COUNT, ZETA_MAX };
static const char *const TWO_RPR_JOINTS[] = {"theta1", "zeta1", "theta2", "zeta2", "theta3"};
static const char *const FIVE_BAR_JOINTS[] = {"theta1", "theta2", "theta3", "theta4"};

const MechanismKind TWO_RPR = {"2rpr", "2-RPR", 5, 3, {0, 1, 3}, 23, TWO_RPR_FIELDS, 2,
                               {1, 3}, TWO_RPR_JOINTS, 2, 2,
                               {"sin(theta2 - theta3) = 0", "zeta2 = 0"}};
const MechanismKind FIVE_BAR = {"fivebar", "five-bar", 4, 2, {0, 1}, FIVE_BAR_PARAMETER_COUNT,
                                five_bar_parameter_names, 0, {0, 0}, FIVE_BAR_JOINTS, 2, 1,
                                {"sin(theta1 + theta3 - theta2 - theta4) = 0", NULL}};

/* math.pi */
static const double PI = 3.141592653589793;
/* five_bar.BOUNDARY_TOLERANCE: the smallest 1 - |cos(elbow angle)| of the closed form. */
#define BOUNDARY_TOLERANCE 1e-9
/* inverse_kinematics: tolerance and max_iterations (their defaults). */
#define IK_TOLERANCE 1e-13
#define IK_ITERATIONS 50

const MechanismKind *mechanism_kind(const char *key) {
    if (strcmp(key, TWO_RPR.key) == 0) return &TWO_RPR;
    if (strcmp(key, FIVE_BAR.key) == 0) return &FIVE_BAR;
    return NULL;
}

/* Python's float %: the sign of the divisor. */
static double python_mod(double x, double y) {
    double r = fmod(x, y);
    if (r != 0.0 && ((y < 0.0) != (r < 0.0))) r += y;
    return r == 0.0 ? copysign(0.0, y) : r;
}

/* wrap_to_pi of two_rpr.py and five_bar.py: [-pi, pi). */
static double wrap_to_pi(double angle) {
    return python_mod(angle + PI, 2.0 * PI) - PI;
}

/* ------------------------------------------------------------------ parameters */
/* TwoRPRParameters.__post_init__: _RANGES in order, then zeta_max (> zeta_min, inf
 * allowed). */
static int two_rpr_check(const double *p, Repr repr, char *error, size_t size) {
    for (int i = 0; i < ZETA_MAX; i++) {
        const char *name = TWO_RPR_FIELDS[i], *unit = "m";
        Bounds bounds = {0};
        if (strcmp(name, "alpha") == 0 || strcmp(name, "beta") == 0) unit = "rad";
        else if (name[0] == 'm') unit = "kg", bounds.has_minimum = bounds.strict = 1;
        else if (name[0] == 'I') unit = "kg m^2", bounds.has_minimum = bounds.strict = 1;
        else if (strcmp(name, "gravity") == 0) unit = "m/s^2", bounds.has_minimum = 1;
        else if (name[0] == 'g' || i == ZETA_MIN) bounds.has_minimum = 1;
        else bounds.has_minimum = bounds.strict = 1;  /* a, b, c */
        if (checks_real_number(p[i], name, unit, &bounds, repr, error, size) != 0) return -1;
    }
    char text[80];
    snprintf(text, sizeof text, "zeta_min = %g m", p[ZETA_MIN]);
    Bounds bounds = {1, 1, 0, 0, 1, p[ZETA_MIN], 0.0, text, NULL};
    return checks_real_number(p[ZETA_MAX], "zeta_max", "m", &bounds, repr, error, size);
}

/* FiveBarParameters.__post_init__: d, mP, gravity >= 0; g_i in [0, r_i]; the others
 * > 0; in the order of the fields. */
static int five_bar_check(const double *p, Repr repr, char *error, size_t size) {
    for (int i = 0; i < FIVE_BAR_PARAMETER_COUNT; i++) {
        const char *name = five_bar_parameter_names[i], *unit = "m";
        char label[64], text[64];
        Bounds bounds = {0};
        bounds.has_minimum = 1;
        if (name[0] == 'm') unit = "kg";
        else if (name[0] == 'I') unit = "kg m^2";
        else if (strcmp(name, "gravity") == 0) unit = "m/s^2";
        if (strcmp(name, "d") == 0 || strcmp(name, "mP") == 0 || strcmp(name, "gravity") == 0) {
        } else if (name[0] == 'g') {
            int link = name[1] - '1';  /* r1 .. r4 are the first fields */
            snprintf(text, sizeof text, "r%c = %g", name[1], p[link]);
            bounds.has_maximum = 1, bounds.maximum = p[link], bounds.maximum_text = text;
        } else {
            bounds.strict = 1;
        }
        snprintf(label, sizeof label, "five-bar parameter %s", name);
        if (checks_real_number(p[i], label, unit, &bounds, repr, error, size) != 0) return -1;
    }
    return 0;
}

int mechanism_make(ClosedChainMechanism *m, const MechanismKind *kind, const double *values,
                   Repr repr, char *error, size_t size) {
    memset(m, 0, sizeof *m);
    m->kind = kind;
    memcpy(m->p, values, (size_t)kind->parameter_count * sizeof *values);
    m->elbows[0] = -1, m->elbows[1] = 1;  /* FIVE_BAR_TASK.elbows */
    return kind == &TWO_RPR ? two_rpr_check(m->p, repr, error, size)
                            : five_bar_check(m->p, repr, error, size);
}

/* ------------------------------------------------------------------ model functions */
void mechanism_task(const ClosedChainMechanism *m, const double *eta, double *x) {
    if (m->kind == &TWO_RPR) two_rpr_task(eta, m->p, x);
    else five_bar_task(eta, m->p, x);
}

void mechanism_closure(const ClosedChainMechanism *m, const double *eta, double *phi) {
    if (m->kind == &TWO_RPR) two_rpr_closure(eta, m->p, phi);
    else five_bar_closure(eta, m->p, phi);
}

void mechanism_jacobian(const ClosedChainMechanism *m, const double *eta, double *j) {
    if (m->kind == &TWO_RPR) two_rpr_jacobian(eta, m->p, j);
    else five_bar_jacobian(eta, m->p, j);
}

void mechanism_jacobian_rate(const ClosedChainMechanism *m, const double *eta,
                             const double *eta_d, double *j_dot) {
    if (m->kind == &TWO_RPR) two_rpr_jacobian_rate(eta, eta_d, m->p, j_dot);
    else five_bar_jacobian_rate(eta, eta_d, m->p, j_dot);
}

void mechanism_jacobian_second_rate(const ClosedChainMechanism *m, const double *eta,
                                    const double *eta_d, const double *eta_dd, double *j_ddot) {
    if (m->kind == &TWO_RPR) two_rpr_jacobian_second_rate(eta, eta_d, eta_dd, m->p, j_ddot);
    else five_bar_jacobian_second_rate(eta, eta_d, eta_dd, m->p, j_ddot);
}

void mechanism_mass_matrix_rate(const ClosedChainMechanism *m, const double *eta,
                                const double *eta_d, double *mass_dot) {
    if (m->kind == &TWO_RPR) two_rpr_mass_matrix_rate(eta, eta_d, m->p, mass_dot);
    else five_bar_mass_matrix_rate(eta, eta_d, m->p, mass_dot);
}

void mechanism_bias_rate(const ClosedChainMechanism *m, const double *eta, const double *eta_d,
                         const double *eta_dd, double *r_dot) {
    if (m->kind == &TWO_RPR) two_rpr_bias_rate(eta, eta_d, eta_dd, m->p, r_dot);
    else five_bar_bias_rate(eta, eta_d, eta_dd, m->p, r_dot);
}

void mechanism_force_matrix(const ClosedChainMechanism *m, const double *j, int selection,
                            double *a_t) {
    int size = m->kind->joints, n = m->kind->actuators;
    for (int i = 0; i < size; i++) {
        for (int k = 0; k < n; k++)
            a_t[i * size + k] = selection && m->kind->actuated[k] == i ? 1.0 : 0.0;
        for (int r = n; r < size; r++) a_t[i * size + r] = j[r * size + i];
    }
}

/* TwoRPR: c = e3 - (zeta2/b) e5 (eq. 46); FiveBar: [0, 0, 1, -r3/r4] (eq. 36). */
void mechanism_consistency(const ClosedChainMechanism *m, const double *eta, double *c) {
    for (int i = 0; i < m->kind->joints; i++) c[i] = i == m->kind->dependent_row ? 1.0 : 0.0;
    if (m->kind == &TWO_RPR) c[4] = -eta[3] / m->p[1];
    else c[3] = -m->p[2] / m->p[3];
}

void mechanism_consistency_rate(const ClosedChainMechanism *m, const double *eta_d,
                                double *c_dot) {
    for (int i = 0; i < m->kind->joints; i++) c_dot[i] = 0.0;
    if (m->kind == &TWO_RPR) c_dot[4] = -eta_d[3] / m->p[1];
}

void mechanism_mass_matrix(const ClosedChainMechanism *m, const double *eta, double *mass) {
    if (m->kind == &TWO_RPR) two_rpr_mass_matrix(eta, m->p, mass);
    else five_bar_mass_matrix(eta, m->p, mass);
}

void mechanism_bias(const ClosedChainMechanism *m, const double *eta, const double *eta_d,
                    double *r) {
    if (m->kind == &TWO_RPR) two_rpr_bias(eta, eta_d, m->p, r);
    else five_bar_bias(eta, eta_d, m->p, r);
}

/* ------------------------------------------------------------------ singularity, stroke */
double mechanism_singularity_angle(const ClosedChainMechanism *m, const double *eta) {
    if (m->kind == &TWO_RPR)  /* wrap(theta2 - theta3 - pi) */
        return wrap_to_pi(eta[2] - eta[4] - PI);
    return wrap_to_pi(eta[0] + eta[2] - eta[1] - eta[3] - PI);  /* theta13 - theta24 - pi */
}

/* TwoRPR: [sin(theta2 - theta3), zeta2 / b]; FiveBar: [sin(theta13 - theta24)]. */
void mechanism_singularity_measures(const ClosedChainMechanism *m, const double *eta,
                                    double *mu) {
    if (m->kind == &TWO_RPR) {
        mu[0] = sin(eta[2] - eta[4]);
        mu[1] = eta[3] / m->p[1];
    } else {
        mu[0] = sin(eta[0] + eta[2] - eta[1] - eta[3]);
    }
}

double mechanism_det_a(const ClosedChainMechanism *m, const double *eta) {
    double j[MECHANISM_MAX_JOINTS * MECHANISM_MAX_JOINTS];
    double a[MECHANISM_MAX_JOINTS * MECHANISM_MAX_JOINTS];
    mechanism_jacobian(m, eta, j);
    mechanism_force_matrix(m, j, 1, a);
    return dense_determinant(m->kind->joints, a);
}

void mechanism_stroke(const ClosedChainMechanism *m, double *lo, double *hi) {
    *lo = m->p[ZETA_MIN], *hi = m->p[ZETA_MAX];
}

int mechanism_stroke_violations(const ClosedChainMechanism *m, const double *eta, int *first) {
    int count = 0;
    for (int k = 0; k < m->kind->stroke_count; k++) {
        double q = eta[m->kind->stroke_joints[k]];
        if (!(m->p[ZETA_MIN] < q && q <= m->p[ZETA_MAX])) {
            if (count++ == 0 && first != NULL) *first = m->kind->stroke_joints[k];
        }
    }
    return count;
}

/* ------------------------------------------------------------------ inverse kinematics */
/* TwoRPR._check_stroke: the first leg outside its stroke. */
static int two_rpr_check_stroke(const ClosedChainMechanism *m, const double *eta,
                                const double *x, Repr repr, char *error, size_t size) {
    int first = 0;
    if (mechanism_stroke_violations(m, eta, &first) == 0) return 0;
    char pose[160];
    checks_list(3, x, repr, pose, sizeof pose);
    snprintf(error, size, "WorkspaceError: task pose x = %s is outside the workspace of the "
             "%s: it needs %s = %g m, the legs allow %g < zeta <= %g m", pose, m->kind->name,
             m->kind->joint_names[first], eta[first], m->p[ZETA_MIN], m->p[ZETA_MAX]);
    return -1;
}

/* TwoRPR.initial_guess: the closed form of _legs, then the stroke. */
static int two_rpr_initial_guess(const ClosedChainMechanism *m, const double *x, double *eta,
                                 Repr repr, char *error, size_t size) {
    const double *p = m->p;  /* a, b, c, alpha = p[0..3] */
    double theta3 = x[2];
    double bx = x[0] - p[2] * cos(theta3 + p[3]), by = x[1] - p[2] * sin(theta3 + p[3]);
    double cdx = bx + p[1] * cos(theta3) - p[0], cdy = by + p[1] * sin(theta3) - 0.0;
    eta[0] = atan2(by, bx), eta[1] = hypot(bx, by);
    eta[2] = atan2(cdy, cdx), eta[3] = hypot(cdx, cdy), eta[4] = theta3;
    return two_rpr_check_stroke(m, eta, x, repr, error, size);
}

/* FiveBar._arm: shoulder and elbow angles of one arm reaching x from base. */
static int five_bar_arm(const ClosedChainMechanism *m, const double *x, double base,
                        double proximal, double distal, int sign, const char *label,
                        double *shoulder, double *elbow, Repr repr, char *error, size_t size) {
    double vx = x[0] - base, vy = x[1] - 0.0;
    double cos_elbow = (vx * vx + vy * vy - pow(proximal, 2) - pow(distal, 2))
                       / (2.0 * proximal * distal);
    if (!(fabs(cos_elbow) < 1.0 - BOUNDARY_TOLERANCE)) {
        char pose[100];
        checks_list(2, x, repr, pose, sizeof pose);
        snprintf(error, size, "WorkspaceError: task pose x = %s is %s the workspace of the %s: "
                 "the %s arm cannot reach it (distance %.6g m, reach [%g, %g] m)", pose,
                 fabs(cos_elbow) <= 1.0 ? "at the boundary of" : "outside", m->kind->name,
                 label, hypot(vx, vy), fabs(proximal - distal), proximal + distal);
        return -1;
    }
    *elbow = sign * acos(cos_elbow);
    *shoulder = atan2(vy, vx) - atan2(distal * sin(*elbow), proximal + distal * cos(*elbow));
    *shoulder = python_mod(*shoulder + PI / 2, 2.0 * PI) - PI / 2;
    return 0;
}

/* FiveBar.initial_guess: both arms in closed form on the branch elbows. */
static int five_bar_initial_guess(const ClosedChainMechanism *m, const double *x, double *eta,
                                  Repr repr, char *error, size_t size) {
    const double *p = m->p;  /* r1, r2, r3, r4, d = p[0..4] */
    if (five_bar_arm(m, x, 0.0, p[0], p[2], m->elbows[0], "left", &eta[0], &eta[2], repr,
                     error, size) != 0)
        return -1;
    return five_bar_arm(m, x, p[4], p[1], p[3], m->elbows[1], "right", &eta[1], &eta[3], repr,
                        error, size);
}

/* max |[f(eta) - x; Phi(eta)]| (NaN if any is). */
static double residual(const ClosedChainMechanism *m, const double *eta, const double *x,
                       double *r) {
    int n = m->kind->actuators;
    double worst = 0.0;
    mechanism_task(m, eta, r);
    for (int i = 0; i < n; i++) r[i] -= x[i];
    mechanism_closure(m, eta, r + n);
    for (int i = 0; i < m->kind->joints; i++) {
        if (isnan(r[i])) return NAN;
        if (fabs(r[i]) > worst) worst = fabs(r[i]);
    }
    return worst;
}

int mechanism_inverse_motion(const ClosedChainMechanism *m, const double *const task[4],
                             const double *guess, double *const motion[4], Repr repr,
                             char *error, size_t size) {
    int size_n = m->kind->joints, n = m->kind->actuators;
    double r[MECHANISM_MAX_JOINTS], j[MECHANISM_MAX_JOINTS * MECHANISM_MAX_JOINTS], worst;
    double *eta = motion[0];
    const double *x = task[0];
    char pose[160];  /* the task pose as the messages show it, written for an error only */
    if (guess != NULL) {
        memcpy(eta, guess, (size_t)size_n * sizeof *eta);
    } else if ((m->kind == &TWO_RPR ? two_rpr_initial_guess(m, x, eta, repr, error, size)
                                    : five_bar_initial_guess(m, x, eta, repr, error, size)) != 0) {
        return -1;
    }
    int finite = 1, iteration;
    for (iteration = 0; iteration < IK_ITERATIONS; iteration++) {
        worst = residual(m, eta, x, r);
        if (worst < IK_TOLERANCE) break;
        mechanism_jacobian(m, eta, j);
        if (dense_solve(size_n, j, r) != 0) {
            checks_list(n, x, repr, pose, sizeof pose);
            snprintf(error, size, "WorkspaceError: task pose x = %s is at a singularity of the "
                     "kinematic Jacobian", pose);
            return -1;
        }
        for (int i = 0; i < size_n; i++) {
            eta[i] = eta[i] - r[i];
            finite = finite && isfinite(eta[i]);
        }
        if (!finite) break;
    }
    if (iteration == IK_ITERATIONS) worst = residual(m, eta, x, r);
    if (!finite || worst > 1e3 * IK_TOLERANCE + 1e-10) {
        checks_list(n, x, repr, pose, sizeof pose);
        snprintf(error, size, "WorkspaceError: task pose x = %s is outside the workspace of the "
                 "%s (inverse kinematics did not converge)", pose, m->kind->name);
        return -1;
    }
    /* J eta_d = [x_d; 0], J eta_dd = [x_dd; 0] - J_dot eta_d,
     * J eta_ddd = [x_ddd; 0] - 2 J_dot eta_dd - J_ddot eta_d (numpy.linalg.solve raises
     * LinAlgError for a singular J). */
    double rates[2][MECHANISM_MAX_JOINTS * MECHANISM_MAX_JOINTS];
    double product[MECHANISM_MAX_JOINTS], second[MECHANISM_MAX_JOINTS];
    int pivots[MECHANISM_MAX_JOINTS];
    mechanism_jacobian(m, eta, j);  /* J(eta), factored once for the three levels */
    if (dense_factor(size_n, j, pivots) != 0) {
        snprintf(error, size, "LinAlgError: Singular matrix");
        return -1;
    }
    for (int level = 1; level <= 3; level++) {
        double *out = motion[level];
        for (int i = 0; i < size_n; i++)
            out[i] = i < n && task[level] != NULL ? task[level][i] : 0.0;
        if (level == 2) {
            mechanism_jacobian_rate(m, eta, motion[1], rates[0]);
            dense_multiply(size_n, size_n, rates[0], motion[1], product);
            for (int i = 0; i < size_n; i++) out[i] -= product[i];
        } else if (level == 3) {
            mechanism_jacobian_second_rate(m, eta, motion[1], motion[2], rates[1]);
            dense_multiply(size_n, size_n, rates[0], motion[2], product);
            dense_multiply(size_n, size_n, rates[1], motion[1], second);
            for (int i = 0; i < size_n; i++) out[i] = out[i] - 2.0 * product[i] - second[i];
        }
        dense_solve_factored(size_n, j, pivots, out);
    }
    return m->kind == &TWO_RPR ? two_rpr_check_stroke(m, eta, x, repr, error, size) : 0;
}

int mechanism_inverse_kinematics(const ClosedChainMechanism *m, const double *x, double *eta,
                                 Repr repr, char *error, size_t size) {
    double rates[3][MECHANISM_MAX_JOINTS];
    const double *const task[4] = {x, NULL, NULL, NULL};
    double *const motion[4] = {eta, rates[0], rates[1], rates[2]};
    return mechanism_inverse_motion(m, task, NULL, motion, repr, error, size);
}

/* Singularity-robust inverse dynamics (see inverse_dynamics.h). */
#include <math.h>
#include <string.h>

#include "singular_values.h"
#include "dense.h"
#include "inverse_dynamics.h"

#define N_MAX MECHANISM_MAX_JOINTS
/* RELATIVE_TIME_STEP: the central-difference step, relative to the motion's time scale. */
#define RELATIVE_TIME_STEP 1e-4
/* math.pi / 2: singular_conditions takes the tolerance as at most pi/2. */
#define HALF_PI 1.5707963267948966

/* y = v^T A for A (size x size): numpy's v @ A. */
static void row_product(int size, const double *v, const double *a, double *y) {
    for (int j = 0; j < size; j++) {
        y[j] = 0.0;
        for (int i = 0; i < size; i++) y[j] += v[i] * a[i * size + j];
    }
}

static double dot(int size, const double *u, const double *v) {
    double sum = 0.0;
    for (int i = 0; i < size; i++) sum += u[i] * v[i];
    return sum;
}

static double largest_magnitude(int size, const double *v) {
    double worst = 0.0;
    for (int i = 0; i < size; i++)
        if (fabs(v[i]) > worst) worst = fabs(v[i]);
    return worst;
}

/* The mechanism's functions along the motion: M eta_dd + R and its first rate
 * M_dot eta_dd + M eta_ddd + R_dot. */
typedef struct {
    double m[N_MAX * N_MAX], m_dot[N_MAX * N_MAX], rhs[N_MAX], rhs_dot[N_MAX];
} Dynamics;

static void dynamics(const ClosedChainMechanism *mech, const double *const motion[4],
                     Dynamics *d) {
    int size = mech->kind->joints;
    double a[N_MAX], b[N_MAX], r[N_MAX];
    mechanism_mass_matrix(mech, motion[0], d->m);
    mechanism_mass_matrix_rate(mech, motion[0], motion[1], d->m_dot);
    dense_multiply(size, size, d->m, motion[2], a);
    mechanism_bias(mech, motion[0], motion[1], r);
    for (int i = 0; i < size; i++) d->rhs[i] = a[i] + r[i];
    dense_multiply(size, size, d->m_dot, motion[2], a);
    dense_multiply(size, size, d->m, motion[3], b);
    mechanism_bias_rate(mech, motion[0], motion[1], motion[2], r);
    for (int i = 0; i < size; i++) d->rhs_dot[i] = a[i] + b[i] + r[i];
}

/* _taylor_step and _shifted: the motion at t + delta from its Taylor expansion (the
 * snap's terms are zero). */
static double taylor_step(int size, const double *const motion[4]) {
    double scale = fmax(largest_magnitude(size, motion[1]),
                        pow(largest_magnitude(size, motion[2]), 0.5));
    scale = fmax(scale, pow(largest_magnitude(size, motion[3]), 1.0 / 3.0));
    return RELATIVE_TIME_STEP / (1.0 + scale);
}

static void shifted(int size, double delta, const double *const motion[4], double out[3][N_MAX]) {
    double d2 = pow(delta, 2) / 2.0, d3 = pow(delta, 3) / 6.0;
    for (int i = 0; i < size; i++) {
        const double eta = motion[0][i], eta_d = motion[1][i], eta_dd = motion[2][i];
        const double eta_ddd = motion[3][i];
        out[0][i] = eta + delta * eta_d + d2 * eta_dd + d3 * eta_ddd;
        out[1][i] = eta_d + delta * eta_dd + d2 * eta_ddd;
        out[2][i] = eta_dd + delta * eta_ddd;
    }
}

/* _modified_equation_rate: B_dot = c_ddot^T A^T + 2 c_dot^T A_dot^T + c^T A_ddot^T and
 * Q_dot = c_ddot^T rhs + 2 c_dot^T rhs_dot + c^T rhs_ddot, with
 * rhs_ddot = M_ddot eta_dd + 2 M_dot eta_ddd + M eta_dddd + R_ddot (eta_dddd = 0). */
static double modified_equation_rate(const ClosedChainMechanism *mech,
                                     const double *const motion[4], const Dynamics *d,
                                     const double *a_t, const double *a_t_dot,
                                     const double *c, const double *c_dot, double *b_dot) {
    int size = mech->kind->joints;
    double delta = taylor_step(size, motion), plus[3][N_MAX], minus[3][N_MAX];
    double high[N_MAX * N_MAX], low[N_MAX * N_MAX], m_ddot[N_MAX * N_MAX];
    double c_ddot[N_MAX], r_ddot[N_MAX], rhs_ddot[N_MAX], u[N_MAX], v[N_MAX], w[N_MAX];
    double j_ddot[N_MAX * N_MAX], a_t_ddot[N_MAX * N_MAX];
    shifted(size, delta, motion, plus);
    shifted(size, -delta, motion, minus);
    mechanism_consistency_rate(mech, plus[1], u);
    mechanism_consistency_rate(mech, minus[1], v);
    for (int i = 0; i < size; i++) c_ddot[i] = (u[i] - v[i]) / (2.0 * delta);
    mechanism_mass_matrix_rate(mech, plus[0], plus[1], high);
    mechanism_mass_matrix_rate(mech, minus[0], minus[1], low);
    for (int i = 0; i < size * size; i++) m_ddot[i] = (high[i] - low[i]) / (2.0 * delta);
    mechanism_bias_rate(mech, plus[0], plus[1], plus[2], u);
    mechanism_bias_rate(mech, minus[0], minus[1], minus[2], v);
    for (int i = 0; i < size; i++) r_ddot[i] = (u[i] - v[i]) / (2.0 * delta);
    dense_multiply(size, size, m_ddot, motion[2], u);
    dense_multiply(size, size, d->m_dot, motion[3], v);
    for (int i = 0; i < size; i++) rhs_ddot[i] = u[i] + 2.0 * v[i] + r_ddot[i];
    mechanism_jacobian_second_rate(mech, motion[0], motion[1], motion[2], j_ddot);
    mechanism_force_matrix(mech, j_ddot, 0, a_t_ddot);
    row_product(size, c_ddot, a_t, u);
    row_product(size, c_dot, a_t_dot, v);
    row_product(size, c, a_t_ddot, w);
    for (int j = 0; j < size; j++) b_dot[j] = u[j] + 2.0 * v[j] + w[j];
    return dot(size, c_ddot, d->rhs) + 2.0 * dot(size, c_dot, d->rhs_dot)
           + dot(size, c, rhs_ddot);
}

void inverse_dynamics(const ClosedChainMechanism *mech, const double *const motion[4],
                      double eps, int robust, InverseDynamicsResult *result) {
    const MechanismKind *kind = mech->kind;
    int size = kind->joints, k = kind->dependent_row;
    const double *eta = motion[0];
    Dynamics d;
    double j[N_MAX * N_MAX], a_t[N_MAX * N_MAX], a_t_dot[N_MAX * N_MAX], c[N_MAX];
    double c_dot[N_MAX], matrix[N_MAX * N_MAX], work[N_MAX * N_MAX], u[N_MAX], v[N_MAX];
    double scale = 1.0;
    dynamics(mech, motion, &d);
    mechanism_jacobian(mech, eta, j);
    mechanism_force_matrix(mech, j, 1, a_t);
    mechanism_jacobian_rate(mech, eta, motion[1], j);
    mechanism_force_matrix(mech, j, 0, a_t_dot);
    mechanism_consistency(mech, eta, c);
    result->consistency_residual = dot(size, c, d.rhs);
    result->singularity_angle = mechanism_singularity_angle(mech, eta);
    result->in_band = robust && fabs(result->singularity_angle) <= eps;
    mechanism_singularity_measures(mech, eta, result->measures);
    double bound = sin(fmin(eps, HALF_PI));
    for (int i = 0; i < kind->singularity_count; i++)
        result->singular[i] = fabs(result->measures[i]) <= bound;

    memcpy(matrix, a_t, sizeof matrix);
    memcpy(result->tau, d.rhs, sizeof d.rhs);
    if (result->in_band) {  /* modified_equation: row k replaced by B tau = Q */
        double b[N_MAX];
        mechanism_consistency_rate(mech, motion[1], c_dot);
        row_product(size, c_dot, a_t, u);
        row_product(size, c, a_t_dot, v);
        for (int i = 0; i < size; i++) b[i] = u[i] + v[i];
        double q = dot(size, c_dot, d.rhs) + dot(size, c, d.rhs_dot);
        double norm_b = sqrt(dot(size, b, b));
        if (norm_b > 0.0) scale = sqrt(dot(size, &a_t[k * size], &a_t[k * size])) / norm_b;
        for (int i = 0; i < size; i++) matrix[k * size + i] = scale * b[i];
        result->tau[k] = scale * q;
    }
    int pivots[N_MAX];  /* the matrix factored once, for tau and tau_dot */
    memcpy(work, matrix, sizeof work);
    if (dense_factor(size, work, pivots) != 0) {  /* numpy's LinAlgError */
        for (int i = 0; i < size; i++) result->tau[i] = result->tau_dot[i] = NAN;
        result->condition_number = INFINITY;
        return;
    }
    dense_solve_factored(size, work, pivots, result->tau);
    dense_multiply(size, size, a_t_dot, result->tau, u);
    for (int i = 0; i < size; i++) result->tau_dot[i] = d.rhs_dot[i] - u[i];
    if (result->in_band) {
        double b_dot[N_MAX];
        double q_dot = modified_equation_rate(mech, motion, &d, a_t, a_t_dot, c, c_dot, b_dot);
        result->tau_dot[k] = scale * (q_dot - dot(size, b_dot, result->tau));
    }
    dense_solve_factored(size, work, pivots, result->tau_dot);
    result->condition_number = condition_number(size, matrix);
}

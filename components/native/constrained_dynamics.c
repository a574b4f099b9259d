/* Constrained forward dynamics (see constrained_dynamics.h). */
#include <math.h>
#include <string.h>

#include "constrained_dynamics.h"
#include "dense.h"

#define MAX MECHANISM_MAX_JOINTS
#define SYSTEM (2 * MECHANISM_MAX_JOINTS)

int constrained_accelerations(const ClosedChainMechanism *m, const double *eta,
                              const double *eta_d, const double *force, double *eta_dd,
                              double *lambda) {
    int size = m->kind->joints, n = m->kind->actuators, total = size + size - n;
    double j[MAX * MAX], j_dot[MAX * MAX], mass[MAX * MAX], r[MAX], g_dot_eta_d[MAX];
    double matrix[SYSTEM * SYSTEM] = {0.0}, rhs[SYSTEM];
    mechanism_jacobian(m, eta, j);
    mechanism_jacobian_rate(m, eta, eta_d, j_dot);
    mechanism_mass_matrix(m, eta, mass);
    mechanism_bias(m, eta, eta_d, r);
    const double *g = j + n * size;  /* G = J[n:] */
    for (int i = 0; i < size; i++)
        for (int k = 0; k < size; k++) matrix[i * total + k] = mass[i * size + k];
    for (int c = 0; c < size - n; c++)
        for (int i = 0; i < size; i++) {
            matrix[i * total + size + c] = -g[c * size + i];
            matrix[(size + c) * total + i] = g[c * size + i];
        }
    for (int i = 0; i < size; i++) rhs[i] = 0.0;  /* Z^T T */
    for (int k = 0; k < n; k++) rhs[m->kind->actuated[k]] = force[k];
    for (int i = 0; i < size; i++) rhs[i] -= r[i];
    dense_multiply(size - n, size, j_dot + n * size, eta_d, g_dot_eta_d);
    for (int c = 0; c < size - n; c++) rhs[size + c] = -g_dot_eta_d[c];
    if (dense_solve(total, matrix, rhs) != 0) return -1;
    memcpy(eta_dd, rhs, (size_t)size * sizeof *rhs);
    if (lambda != NULL) memcpy(lambda, rhs + size, (size_t)(size - n) * sizeof *rhs);
    return 0;
}

/* correction = W G^T (G W G^T)^-1 v at eta (G = J(eta)[n:]). */
static int correction(const ClosedChainMechanism *m, const double *w, const double *eta,
                      double *v, double *out) {
    int size = m->kind->joints, n = m->kind->actuators, rows = size - n;
    double j[MAX * MAX], wg[MAX * MAX], column[MAX], gwg[MAX * MAX];
    mechanism_jacobian(m, eta, j);
    const double *g = j + n * size;
    for (int c = 0; c < rows; c++) {  /* column c of W G^T is W (row c of G) */
        dense_multiply(size, size, w, g + c * size, column);
        for (int i = 0; i < size; i++) wg[i * rows + c] = column[i];
    }
    for (int r = 0; r < rows; r++)
        for (int c = 0; c < rows; c++) {
            double sum = 0.0;
            for (int i = 0; i < size; i++) sum += g[r * size + i] * wg[i * rows + c];
            gwg[r * rows + c] = sum;
        }
    if (dense_solve(rows, gwg, v) != 0) return -1;
    dense_multiply(size, rows, wg, v, out);
    return 0;
}

int constrained_project(const ClosedChainMechanism *m, double *eta, double *eta_d) {
    int size = m->kind->joints, n = m->kind->actuators;
    double mass[MAX * MAX], w[MAX * MAX], phi[MAX], delta[MAX], j[MAX * MAX], g_eta_d[MAX];
    int pivots[MAX];
    mechanism_mass_matrix(m, eta, mass);
    if (dense_factor(size, mass, pivots) != 0) return -1;
    for (int c = 0; c < size; c++) {  /* W = M^-1, column by column */
        double e[MAX] = {0.0};
        e[c] = 1.0;
        dense_solve_factored(size, mass, pivots, e);
        for (int i = 0; i < size; i++) w[i * size + c] = e[i];
    }
    for (int iteration = 0; iteration < CONSTRAINED_PROJECTION_ITERATIONS; iteration++) {
        double worst = 0.0;
        int nan = 0;
        mechanism_closure(m, eta, phi);
        for (int i = 0; i < size - n; i++) {
            nan = nan || isnan(phi[i]);
            if (fabs(phi[i]) > worst) worst = fabs(phi[i]);
        }
        if (!nan && worst < CONSTRAINED_POSITION_TOLERANCE) break;
        if (correction(m, w, eta, phi, delta) != 0) return -1;
        for (int i = 0; i < size; i++) eta[i] = eta[i] - delta[i];
    }
    mechanism_jacobian(m, eta, j);
    dense_multiply(size - n, size, j + n * size, eta_d, g_eta_d);
    if (correction(m, w, eta, g_eta_d, delta) != 0) return -1;
    for (int i = 0; i < size; i++) eta_d[i] = eta_d[i] - delta[i];
    return 0;
}

/* One stage of RK4: the derivative (q_d, q_dd) at (q, v) under force + rate (offset). */
static int derivative(const ClosedChainMechanism *m, const double *q, const double *v,
                      const double *force, const double *rate, double offset, double *q_d,
                      double *q_dd) {
    double held[3];
    for (int k = 0; k < m->kind->actuators; k++) held[k] = force[k] + rate[k] * offset;
    memcpy(q_d, v, (size_t)m->kind->joints * sizeof *v);
    return constrained_accelerations(m, q, v, held, q_dd, NULL);
}

int constrained_step(const ClosedChainMechanism *m, double *eta, double *eta_d, double h,
                     const double *force, const double *rate, int substeps) {
    int size = m->kind->joints;
    double dt = h / substeps;
    double k[4][2][MAX], q[MAX], v[MAX];
    for (int s = 0; s < substeps; s++) {
        double offset = s * dt;
        static const double fraction[4] = {0.0, 0.5, 0.5, 1.0};
        for (int stage = 0; stage < 4; stage++) {
            if (stage == 0) {
                memcpy(q, eta, (size_t)size * sizeof *q);
                memcpy(v, eta_d, (size_t)size * sizeof *v);
            } else {
                /* eta + dt / 2 * k[0] (stages 2, 3), eta + dt * k[0] (stage 4) */
                double step = stage == 3 ? dt : dt / 2;
                for (int i = 0; i < size; i++) {
                    q[i] = eta[i] + step * k[stage - 1][0][i];
                    v[i] = eta_d[i] + step * k[stage - 1][1][i];
                }
            }
            if (derivative(m, q, v, force, rate, offset + fraction[stage] * dt, k[stage][0],
                           k[stage][1]) != 0)
                return -1;
        }
        for (int i = 0; i < size; i++) {
            eta[i] = eta[i] + dt / 6 * (k[0][0][i] + 2 * k[1][0][i] + 2 * k[2][0][i] + k[3][0][i]);
            eta_d[i] = eta_d[i] + dt / 6 * (k[0][1][i] + 2 * k[1][1][i] + 2 * k[2][1][i]
                                            + k[3][1][i]);
        }
        if (constrained_project(m, eta, eta_d) != 0) return -1;
    }
    return 0;
}

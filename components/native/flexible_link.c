/* The C twin of components/flexible_link (see flexible_link.h); the equation numbers are
 * those of modes.py and model.py. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "bracketed_root.h"
#include "dense.h"
#include "flexible_link.h"
#include "gauss_legendre.h"
#include "matrix_exponential.h"
#include "null_vector.h"
#include "symmetric_eigen.h"

#define MAX_N (FLEXIBLE_LINK_MAX_MODES + 1)
#define NODES FLEXIBLE_LINK_NODES

static const double PI = 3.14159265358979323846;
static const double LAMBDA_START = 1e-2, LAMBDA_STEP = 1e-2;  /* modes.py */
static const int CHUNK = 400;

/* The basis functions (2) or their k-th derivative in xi at (lambda, xi): cos, sin,
 * exp(-lambda xi), exp(-lambda (1 - xi)). */
static void basis(double lambda, double xi, int k, double out[4]) {
    double argument = lambda * xi, power = pow(lambda, k), shift = k * PI / 2;
    out[0] = power * cos(argument + shift);
    out[1] = power * sin(argument + shift);
    out[2] = pow(-lambda, k) * exp(-argument);
    out[3] = power * exp(-lambda * (1.0 - xi));
}

static double dot4(const double a[4], const double b[4]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

/* The boundary matrix B(lambda) of the clamped root (4) and the tip payload (3), each
 * row divided by its largest magnitude (modes.py, _normalised_determinant). */
typedef struct { double mu, j_e; } Payload;

static void boundary(const Payload *payload, double lambda, double b[16]) {
    double l4 = pow(lambda, 4), b0[4], b1[4], b2[4], b3[4];
    basis(lambda, 0.0, 0, b);
    basis(lambda, 0.0, 1, b + 4);
    basis(lambda, 1.0, 0, b0);
    basis(lambda, 1.0, 1, b1);
    basis(lambda, 1.0, 2, b2);
    basis(lambda, 1.0, 3, b3);
    for (int j = 0; j < 4; j++) {
        b[8 + j] = b2[j] - l4 * payload->j_e * b1[j];   /* moment */
        b[12 + j] = b3[j] + l4 * payload->mu * b0[j];   /* shear */
    }
    for (int i = 0; i < 4; i++) {
        double scale = 0.0;
        for (int j = 0; j < 4; j++) scale = fmax(scale, fabs(b[4 * i + j]));
        for (int j = 0; j < 4; j++) b[4 * i + j] /= scale;
    }
}

static double characteristic(double lambda, void *context) {
    double b[16];
    boundary(context, lambda, b);
    return dense_determinant(4, b);
}

static void payload_of(const FlexibleLinkParameters *p, Payload *payload) {
    payload->mu = p->Me / (p->rhoA * p->L);               /* tip_mass_ratio */
    payload->j_e = p->Je / (p->rhoA * pow(p->L, 3));      /* tip_inertia_ratio */
}

/* modes.py, find_eigenvalues: the sign changes of det B on the grid lambda = low + k
 * LAMBDA_STEP, chunk by chunk, each refined by Brent's method; the count smallest into
 * lambda. 0, or -1 if they are not found below lambda = 1e4. */
static int eigenvalues(const FlexibleLinkParameters *p, int count, double *lambda) {
    Payload payload;
    payload_of(p, &payload);
    double roots[CHUNK + FLEXIBLE_LINK_MAX_MODES], low = LAMBDA_START;
    int found = 0;
    while (found < count) {
        double grid[CHUNK + 1], values[CHUNK + 1];
        for (int k = 0; k <= CHUNK; k++) {
            grid[k] = low + LAMBDA_STEP * k;
            values[k] = characteristic(grid[k], &payload);
        }
        for (int i = 0; i < CHUNK; i++) {
            double sign = (values[i] > 0.0) - (values[i] < 0.0);
            double next = (values[i + 1] > 0.0) - (values[i + 1] < 0.0);
            if (!(sign * next <= 0.0) || found >= CHUNK + FLEXIBLE_LINK_MAX_MODES) continue;
            if (values[i] == 0.0) {
                roots[found++] = grid[i];
            } else if (values[i + 1] != 0.0) {
                double root;
                if (bracketed_root(characteristic, &payload, grid[i], grid[i + 1], 1e-15,
                                   4 * DBL_EPSILON, 200, &root) != 0)
                    return -1;  /* scipy's brentq raises (not converged) */
                roots[found++] = root;
            }
        }
        low = grid[CHUNK];
        if (low > 1e4) return -1;
    }
    for (int i = 1; i < found; i++)  /* sorted */
        for (int k = i; k > 0 && roots[k] < roots[k - 1]; k--) {
            double t = roots[k];
            roots[k] = roots[k - 1];
            roots[k - 1] = t;
        }
    memcpy(lambda, roots, sizeof(double) * count);
    return 0;
}

/* CantileverModes: the eigenvalues and the coefficients of the mode shapes, normalised
 * by (6) with phi_i(L) > 0. */
static int cantilever_modes(FlexibleLink *link, const double *xi, const double *weights) {
    const FlexibleLinkParameters *p = &link->parameters;
    Payload payload;
    payload_of(p, &payload);
    if (eigenvalues(p, p->modes, link->eigenvalues) != 0) return -1;
    for (int i = 0; i < p->modes; i++) {
        double lambda = link->eigenvalues[i], b[16], *a = link->coefficients[i];
        double tip_basis[4], slope_basis[4], at[4];
        boundary(&payload, lambda, b);
        if (null_vector(4, b, a) != 0) return -1;
        basis(lambda, 1.0, 0, tip_basis);
        basis(lambda, 1.0, 1, slope_basis);
        double tip = dot4(tip_basis, a), slope = dot4(slope_basis, a), integral = 0.0;
        for (int k = 0; k < NODES; k++) {
            basis(lambda, xi[k], 0, at);
            double value = dot4(at, a);
            integral += weights[k] * (value * value);
        }
        double norm = integral + payload.mu * (tip * tip) + payload.j_e * (slope * slope);
        double factor = copysign(1.0, fabs(tip) > 1e-9 ? tip : slope) / sqrt(norm);
        for (int j = 0; j < 4; j++) a[j] *= factor;
    }
    return 0;
}

/* Phi_i^(k)(xi), CantileverModes.dimensionless. */
static double shape(const FlexibleLink *link, int i, double xi, int k) {
    double at[4];
    basis(link->eigenvalues[i], xi, k, at);
    return dot4(at, link->coefficients[i]);
}

/* M and K of (9) by quadrature, symmetrised as model.py does. */
static void mass_and_stiffness(FlexibleLink *link, const double *xi, const double *weights) {
    const FlexibleLinkParameters *p = &link->parameters;
    int n = p->modes, N = n + 1;
    double values[FLEXIBLE_LINK_MAX_MODES][NODES], curvature[FLEXIBLE_LINK_MAX_MODES][NODES];
    double tip[FLEXIBLE_LINK_MAX_MODES], slope[FLEXIBLE_LINK_MAX_MODES];
    double mass[MAX_N * MAX_N], stiffness[MAX_N * MAX_N] = {0.0};
    double L = p->L, rhoA = p->rhoA;
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < NODES; k++) {
            values[i][k] = shape(link, i, xi[k], 0);
            curvature[i][k] = shape(link, i, xi[k], 2);
        }
        tip[i] = shape(link, i, 1.0, 0);
        slope[i] = shape(link, i, 1.0, 1);
    }
    /* total_inertia */
    mass[0] = p->Ih + rhoA * pow(L, 3) / 3.0 + p->Me * pow(L, 2) + p->Je;
    for (int i = 0; i < n; i++) {
        double moment = 0.0;
        for (int k = 0; k < NODES; k++) moment += values[i][k] * (weights[k] * xi[k]);
        mass[i + 1] = mass[(i + 1) * N] = rhoA * pow(L, 2) * moment + p->Me * L * tip[i]
                                          + p->Je * slope[i] / L;
        for (int j = 0; j < n; j++) {
            double m = 0.0, s = 0.0;
            for (int k = 0; k < NODES; k++) {
                m += rhoA * L * (values[i][k] * weights[k]) * values[j][k];
                s += p->EI / pow(L, 3) * (curvature[i][k] * weights[k]) * curvature[j][k];
            }
            mass[(i + 1) * N + j + 1] = m + p->Me * (tip[i] * tip[j])
                                        + p->Je * (slope[i] * slope[j]) / pow(L, 2);
            stiffness[(i + 1) * N + j + 1] = s;
        }
    }
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            link->mass[i * N + j] = 0.5 * (mass[i * N + j] + mass[j * N + i]);
            link->stiffness[i * N + j] = 0.5 * (stiffness[i * N + j] + stiffness[j * N + i]);
        }
}

/* C of (11) from the hub-free modes K psi = Omega^2 M psi, Psi^T M Psi = I. */
static int modal_damping(FlexibleLink *link) {
    const FlexibleLinkParameters *p = &link->parameters;
    int N = link->coordinates;
    double omega_sq[MAX_N], psi[MAX_N * MAX_N], m_psi[MAX_N * MAX_N], damping[MAX_N * MAX_N];
    if (symmetric_eigen(N, link->stiffness, link->mass, omega_sq, psi) != 0) return -1;
    double factor[MAX_N];
    for (int k = 0; k < N; k++)
        factor[k] = 2.0 * p->zeta * (k == 0 ? 0.0 : sqrt(fmax(omega_sq[k], 0.0)));
    for (int i = 0; i < N; i++)
        for (int k = 0; k < N; k++) {
            double s = 0.0;
            for (int j = 0; j < N; j++) s += link->mass[i * N + j] * psi[j * N + k];
            m_psi[i * N + k] = s;
        }
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            double s = 0.0;
            for (int k = 0; k < N; k++) s += m_psi[i * N + k] * factor[k] * m_psi[j * N + k];
            damping[i * N + j] = i == 0 || j == 0 ? 0.0 : s;  /* exact: C e_0 = 0 */
        }
    damping[0] = p->hub_damping;
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++)
            link->damping[i * N + j] = 0.5 * (damping[i * N + j] + damping[j * N + i]);
    return 0;
}

/* The state space (12) and the output matrix. */
static int state_space(FlexibleLink *link) {
    int N = link->coordinates, S = link->states;
    double inverse[MAX_N * MAX_N];
    for (int j = 0; j < N; j++) {  /* numpy.linalg.inv: the solves of the identity */
        double lu[MAX_N * MAX_N], column[MAX_N] = {0.0};
        memcpy(lu, link->mass, sizeof(double) * N * N);
        column[j] = 1.0;
        if (dense_solve(N, lu, column) != 0) return -1;
        for (int i = 0; i < N; i++) inverse[i * N + j] = column[i];
    }
    memset(link->a, 0, sizeof link->a);
    memset(link->b, 0, sizeof link->b);
    memset(link->c, 0, sizeof link->c);
    for (int i = 0; i < N; i++) {
        link->a[i * S + N + i] = 1.0;
        for (int j = 0; j < N; j++) {
            double k = 0.0, d = 0.0;
            for (int m = 0; m < N; m++) {
                k += -inverse[i * N + m] * link->stiffness[m * N + j];
                d += -inverse[i * N + m] * link->damping[m * N + j];
            }
            link->a[(N + i) * S + j] = k;
            link->a[(N + i) * S + N + j] = d;
        }
        link->b[N + i] = inverse[i * N];
    }
    double L = link->parameters.L, *c = link->c;
    c[0] = 1.0;
    c[S + N] = 1.0;
    c[2 * S + N] = L;
    c[3 * S] = L;
    c[4 * S + N] = L;
    for (int i = 1; i < N; i++)  /* phi_i(L) */
        c[3 * S + i] = c[4 * S + N + i] = shape(link, i - 1, 1.0, 0);
    return 0;
}

int flexible_link_make(FlexibleLink *link, const FlexibleLinkParameters *parameters) {
    double nodes[NODES], weights[NODES], xi[NODES], w[NODES];
    memset(link, 0, sizeof *link);
    link->parameters = *parameters;
    link->coordinates = parameters->modes + 1;
    link->states = 2 * link->coordinates;
    gauss_legendre(NODES, nodes, weights);
    for (int k = 0; k < NODES; k++) {
        xi[k] = 0.5 * (nodes[k] + 1.0);
        w[k] = 0.5 * weights[k];
    }
    if (cantilever_modes(link, xi, w) != 0) return -1;
    mass_and_stiffness(link, xi, w);
    if (modal_damping(link) != 0 || state_space(link) != 0) return -1;
    int S = link->states;
    for (int i = 0; i < S * S; i++) if (!isfinite(link->a[i])) return -1;
    return 0;
}

int flexible_link_discretize(FlexibleLink *link, double h) {
    if (h == link->step) return 0;
    int S = link->states, n = S + 1;
    double augmented[(FLEXIBLE_LINK_MAX_STATES + 1) * (FLEXIBLE_LINK_MAX_STATES + 1)] = {0.0};
    double exponential[(FLEXIBLE_LINK_MAX_STATES + 1) * (FLEXIBLE_LINK_MAX_STATES + 1)];
    for (int i = 0; i < S; i++) {
        for (int j = 0; j < S; j++) augmented[i * n + j] = link->a[i * S + j] * h;
        augmented[i * n + S] = link->b[i] * h;
    }
    if (matrix_exponential(n, augmented, exponential, NULL, NULL) != 0) return -1;
    for (int i = 0; i < S; i++) {
        for (int j = 0; j < S; j++) link->ad[i * S + j] = exponential[i * n + j];
        link->bd[i] = exponential[i * n + S];
    }
    link->step = h;
    return 0;
}

void flexible_link_step(const FlexibleLink *link, const double *state, double torque,
                        double *next) {
    int S = link->states;
    dense_multiply(S, S, link->ad, state, next);
    for (int i = 0; i < S; i++) next[i] += link->bd[i] * torque;
}

void flexible_link_outputs(const FlexibleLink *link, const double *state, double *out) {
    dense_multiply(FLEXIBLE_LINK_OUTPUTS, link->states, link->c, state, out);
}

double flexible_link_energy(const FlexibleLink *link, const double *state) {
    int N = link->coordinates;
    const double *position = state, *velocity = state + N;
    double kinetic = 0.0, elastic = 0.0;
    for (int j = 0; j < N; j++) {
        double mv = 0.0, kp = 0.0;
        for (int i = 0; i < N; i++) {
            mv += 0.5 * velocity[i] * link->mass[i * N + j];
            kp += 0.5 * position[i] * link->stiffness[i * N + j];
        }
        kinetic += mv * velocity[j];
        elastic += kp * position[j];
    }
    return kinetic + elastic;
}

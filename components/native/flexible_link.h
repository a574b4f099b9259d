/*
 * Single flexible link, assumed modes (Kwon & Book 1994, as in Ryu, Kwon & Hannaford):
 * the C twin of components/flexible_link (modes.py, model.py). From the parameters alone
 * it finds the clamped-free eigenvalues of the beam with its tip payload (the frequency
 * equation det B(lambda) = 0, bracketed on a grid and refined by Brent's method), the
 * mode shapes (the null vectors of B), the mass and stiffness matrices by Gauss-Legendre
 * quadrature, the modal damping from the hub-free modes, the state space (12) and its
 * exact zero-order-hold discretisation over a step (a matrix exponential): the same
 * equations in the same order of operations as the Python.
 */
#ifndef MCOSIM_FLEXIBLE_LINK_H
#define MCOSIM_FLEXIBLE_LINK_H

#define FLEXIBLE_LINK_MAX_MODES 6                               /* MAX_MODES */
#define FLEXIBLE_LINK_MAX_STATES (2 * (FLEXIBLE_LINK_MAX_MODES + 1))
#define FLEXIBLE_LINK_NODES 96                                  /* QUADRATURE_NODES */
#define FLEXIBLE_LINK_OUTPUTS 5  /* theta, theta_dot, v_a, y_tip, v_e (OUTPUT_NAMES) */

typedef struct {
    double EI, rhoA, L, Me, Je, Ih, zeta, hub_damping;  /* FlexibleLinkParameters */
    int modes;
} FlexibleLinkParameters;

typedef struct {
    FlexibleLinkParameters parameters;
    int coordinates, states;                  /* N = modes + 1, 2 N */
    double eigenvalues[FLEXIBLE_LINK_MAX_MODES];           /* lambda_i = beta_i L */
    double coefficients[FLEXIBLE_LINK_MAX_MODES][4];       /* a_i of the basis (2) */
    double mass[(FLEXIBLE_LINK_MAX_MODES + 1) * (FLEXIBLE_LINK_MAX_MODES + 1)];  /* (9) */
    double stiffness[(FLEXIBLE_LINK_MAX_MODES + 1) * (FLEXIBLE_LINK_MAX_MODES + 1)];
    double damping[(FLEXIBLE_LINK_MAX_MODES + 1) * (FLEXIBLE_LINK_MAX_MODES + 1)];  /* (11) */
    double a[FLEXIBLE_LINK_MAX_STATES * FLEXIBLE_LINK_MAX_STATES];  /* (12) */
    double b[FLEXIBLE_LINK_MAX_STATES];
    double c[FLEXIBLE_LINK_OUTPUTS * FLEXIBLE_LINK_MAX_STATES];
    double step;                              /* h of ad, bd; 0 before the first */
    double ad[FLEXIBLE_LINK_MAX_STATES * FLEXIBLE_LINK_MAX_STATES];
    double bd[FLEXIBLE_LINK_MAX_STATES];
} FlexibleLink;

/* FlexibleLink(parameters) for valid parameters (FlexibleLinkParameters' checks made by
 * the caller). Returns 0, or -1 if the numerics fail (an eigenvalue not found, a mode
 * shape or a matrix that is not finite). */
int flexible_link_make(FlexibleLink *link, const FlexibleLinkParameters *parameters);

/* FlexibleLink.discretize(h): A_d, B_d of expm([[A, B], [0, 0]] h), kept for the next
 * call with the same h. Returns 0, or -1 if the exponential fails. */
int flexible_link_discretize(FlexibleLink *link, double h);

/* FlexibleLink.step: next = A_d state + B_d torque over the step discretised last. */
void flexible_link_step(const FlexibleLink *link, const double *state, double torque,
                        double *next);

/* FlexibleLink.outputs: C_y state (theta, theta_dot, v_a, y_tip, v_e). */
void flexible_link_outputs(const FlexibleLink *link, const double *state, double *out);

/* FlexibleLink.energy: 1/2 p_dot^T M p_dot + 1/2 p^T K p [J], (7)-(8). */
double flexible_link_energy(const FlexibleLink *link, const double *state);

#endif

/*
 * Closed-chain mechanisms (Ider, eqs. 1-8): the C twin of
 * components/closed_chain/mechanism.py with its two mechanisms, the 2-RPR
 * (components/closed_chain/two_rpr.py) and the five-bar (five_bar.py), built from the
 * flat parameter dictionary of mechanisms.py. The model functions (task, closure, J, M,
 * R and their rates) are the generated ones (two_rpr_generated.c, five_bar_generated.c,
 * from the sympy derivations); the rest is written here once, in the order of operations
 * of the Python.
 */
#ifndef MCOSIM_CLOSED_CHAIN_MECHANISM_H
#define MCOSIM_CLOSED_CHAIN_MECHANISM_H

#include <stddef.h>

#include "checks.h"

#define MECHANISM_MAX_JOINTS 5
#define MECHANISM_MAX_PARAMETERS 23

typedef struct ClosedChainMechanism ClosedChainMechanism;

/* A kind of mechanism: the class attributes and methods of its Python class. */
typedef struct {
    const char *key;         /* the name of mechanisms.MECHANISMS: "2rpr", "fivebar" */
    const char *name;        /* "2-RPR", "five-bar" */
    int joints, actuators;   /* N and n; the task has n coordinates */
    int actuated[3];         /* indices into eta of the actuated joints */
    int parameter_count;     /* the fields of its parameters' dataclass */
    const char *const *parameter_names;  /* in the order of that dataclass */
    int stroke_count;        /* prismatic joints with a stroke */
    int stroke_joints[2];
    const char *const *joint_names;
    int dependent_row;       /* the row of A^T the consistency combination replaces */
    int singularity_count;   /* drive_singularities: one measure mu_i each */
    const char *singularity_conditions[2];  /* their condition, as the Python states it */
} MechanismKind;

extern const MechanismKind TWO_RPR, FIVE_BAR;

struct ClosedChainMechanism {
    const MechanismKind *kind;
    double p[MECHANISM_MAX_PARAMETERS];  /* the dataclass's fields, in its order */
    int elbows[2];                       /* five-bar: the assembly branch */
};

/* The kind named ``key`` ("2rpr" or "fivebar"), or NULL. */
const MechanismKind *mechanism_kind(const char *key);

/* make_mechanism: the mechanism of the values (the dataclass's fields in its order),
 * validated as its parameters' __post_init__; 0, or -1 with the ValueError's message. */
int mechanism_make(ClosedChainMechanism *m, const MechanismKind *kind, const double *values,
                   Repr repr, char *error, size_t size);

void mechanism_task(const ClosedChainMechanism *m, const double *eta, double *x);
void mechanism_closure(const ClosedChainMechanism *m, const double *eta, double *phi);
void mechanism_jacobian(const ClosedChainMechanism *m, const double *eta, double *j);
void mechanism_jacobian_rate(const ClosedChainMechanism *m, const double *eta,
                             const double *eta_d, double *j_dot);
void mechanism_jacobian_second_rate(const ClosedChainMechanism *m, const double *eta,
                                    const double *eta_d, const double *eta_dd, double *j_ddot);
void mechanism_mass_matrix(const ClosedChainMechanism *m, const double *eta, double *mass);
void mechanism_mass_matrix_rate(const ClosedChainMechanism *m, const double *eta,
                                const double *eta_d, double *mass_dot);
void mechanism_bias(const ClosedChainMechanism *m, const double *eta, const double *eta_d,
                    double *r);
void mechanism_bias_rate(const ClosedChainMechanism *m, const double *eta, const double *eta_d,
                         const double *eta_dd, double *r_dot);

/* force_matrix and its rates: A^T = [Z^T G^T] (selection 1) or [0 G^T] (selection 0),
 * G the closure rows of j (J, J_dot or J_ddot). */
void mechanism_force_matrix(const ClosedChainMechanism *m, const double *j, int selection,
                            double *a_t);

/* consistency_coefficients c(eta) (c^T A^T = 0 at the singularity, c[dependent_row] = 1)
 * and consistency_coefficients_rate. */
void mechanism_consistency(const ClosedChainMechanism *m, const double *eta, double *c);
void mechanism_consistency_rate(const ClosedChainMechanism *m, const double *eta_d,
                                double *c_dot);

/* drive_singularity_measures: mu_i, kind->singularity_count of them. */
void mechanism_singularity_measures(const ClosedChainMechanism *m, const double *eta,
                                    double *mu);

/* The signed angle that is zero at the drive singularity (singularity_angle). */
double mechanism_singularity_angle(const ClosedChainMechanism *m, const double *eta);

/* det A, A^T = [Z^T G^T] (det_a, numpy.linalg.det). */
double mechanism_det_a(const ClosedChainMechanism *m, const double *eta);

/* stroke_violations: how many joints are outside their stroke lo < q <= hi (a NaN is);
 * the first's index into eta in *first (if not NULL). lo, hi: mechanism_stroke. */
int mechanism_stroke_violations(const ClosedChainMechanism *m, const double *eta, int *first);
void mechanism_stroke(const ClosedChainMechanism *m, double *lo, double *hi);

/* inverse_kinematics(x)[0]: eta of the task pose x (initial guess, Newton's method, the
 * stroke); 0, or -1 with the error's message (its class name first). */
int mechanism_inverse_kinematics(const ClosedChainMechanism *m, const double *x, double *eta,
                                 Repr repr, char *error, size_t size);

/* inverse_kinematics(x, x_d, x_dd, x_ddd, guess): motion[0..3] = eta and its first three
 * time derivatives for the task task[0] and its derivatives task[1..3] (NULL: zero);
 * Newton's method from guess (NULL: initial_guess). 0, or -1 with the error's message
 * (its class name first: WorkspaceError, LinAlgError). */
int mechanism_inverse_motion(const ClosedChainMechanism *m, const double *const task[4],
                             const double *guess, double *const motion[4], Repr repr,
                             char *error, size_t size);

#endif

/*
 * Straight-line task-space trajectory source: the C twin of the profiles and the line of
 * components/line_trajectory.py, the same equations in the same order of operations.
 *
 * The desired motion runs along a fixed line, x_d(t) = x_start + s(t) u, with a scalar
 * path profile s(t): the rest-to-rest cubic (Ider's naive law), a trapezoidal velocity,
 * or a general polynomial (e.g. Ider's sixth-order laws, eqs. 37 and 47). Every profile
 * holds s(t0) before its start time t0 and s(t0 + T) after its end, with zero
 * derivatives. The virtual energy the source delivers against the virtual feedback force
 * is virtual_energy.h's (Ryu, Kwon & Hannaford, the network view).
 */
#ifndef MCOSIM_LINE_TRAJECTORY_H
#define MCOSIM_LINE_TRAJECTORY_H

#define LINE_COORDINATES 3       /* task coordinates of the line */
#define LINE_MAX_COEFFICIENTS 12 /* MAX_COEFFICIENTS: most coefficients of a polynomial */

enum ProfileKind { CUBIC_PROFILE, TRAPEZOIDAL_PROFILE, POLYNOMIAL_PROFILE };

typedef struct {
    enum ProfileKind kind;
    double duration, start_time;  /* T > 0 [s], t0 >= 0 [s] */
    double length;                /* L [m] (cubic, trapezoidal) */
    /* trapezoidal: min(v_max, 2 L / T) [m/s], t_a [s], a = v_peak / t_a (inf if t_a = 0) */
    double peak_velocity, acceleration_time, acceleration;
    /* polynomial: c and its first three derivatives (numpy's polyder), lowest order
     * first, sizes[k] coefficients each */
    double polynomials[4][LINE_MAX_COEFFICIENTS];
    int sizes[4];
} PathProfile;

/* (s, s_dot, s_ddot, s_dddot) */
typedef struct {
    double s[4];
} PathValues;

typedef struct {
    double start[LINE_COORDINATES];      /* x_start [m] */
    double direction[LINE_COORDINATES];  /* u, normalised */
    PathProfile profile;
} LineTrajectory;

typedef struct {
    double x[LINE_COORDINATES], v[LINE_COORDINATES], a[LINE_COORDINATES],
        j[LINE_COORDINATES];  /* x_d, v_d, a_d, j_d */
} LineMotion;

/* CubicProfile: s = 3 L tau^2 - 2 L tau^3, tau = (t - t0) / T (zero velocity at both
 * ends; the acceleration jumps there). Checks: the FMU's parameter ranges. */
PathProfile cubic_profile(double length, double duration, double start_time);

/* TrapezoidalProfile: accelerate for t_a, cruise at v_max, decelerate. The area under the
 * velocity is L = v_max (T - t_a), hence t_a = T - L / v_max; reaching L needs
 * v_max >= L / T; if v_max >= 2 L / T the profile is triangular with peak 2 L / T and
 * t_a = T / 2. The jerk impulses at the corners are omitted (the jerk is 0). Returns 0,
 * or -1 when v_max < L / T (TrapezoidalProfile refuses it). */
int trapezoidal_profile(PathProfile *profile, double length, double duration,
                        double max_velocity, double start_time);

/* PolynomialProfile: s(t) = sum_i c_i (t - t0)^i for 0 <= t - t0 <= T, ``count`` (1 to
 * LINE_MAX_COEFFICIENTS) coefficients lowest order first. */
PathProfile polynomial_profile(int count, const double *coefficients, double duration,
                               double start_time);

/* _PathProfile.evaluate(t): s and its first three time derivatives at time t [s]. */
PathValues path_profile_evaluate(const PathProfile *profile, double t);

/* LineTrajectory(start, direction, profile): 0, or -1 when |direction| <= the tolerance
 * (unit_vector refuses it). */
int line_trajectory_make(LineTrajectory *line, const double start[LINE_COORDINATES],
                         const double direction[LINE_COORDINATES], PathProfile profile);

/* LineTrajectory.along(path): x_d = x_start + s u, v_d, a_d, j_d = s_dot u, s_ddot u,
 * s_dddot u. */
LineMotion line_trajectory_along(const LineTrajectory *line, PathValues path);

/* LineTrajectory.position(t): x_d = x_start + s(t) u alone (s as _PathProfile.position). */
void line_trajectory_position(const LineTrajectory *line, double t,
                              double x[LINE_COORDINATES]);

#endif

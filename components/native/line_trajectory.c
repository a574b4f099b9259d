/* The C twin of components/line_trajectory.py (see line_trajectory.h). */
#include <math.h>
#include <string.h>

#include "checks.h"
#include "line_trajectory.h"

/* Python's x**2 and x**3: libm's pow, as CPython calls it. GCC turns pow(x, 2.0) into
 * x * x, which differs from glibc's pow in the last bit about once in a thousand, so the
 * call goes through a pointer the compiler cannot see through. */
static double (*volatile power)(double, double) = pow;

static PathProfile timed(enum ProfileKind kind, double duration, double start_time) {
    PathProfile profile;
    memset(&profile, 0, sizeof profile);
    profile.kind = kind;
    profile.duration = duration;
    profile.start_time = start_time;
    return profile;
}

PathProfile cubic_profile(double length, double duration, double start_time) {
    PathProfile profile = timed(CUBIC_PROFILE, duration, start_time);
    profile.length = length;
    return profile;
}

int trapezoidal_profile(PathProfile *profile, double length, double duration,
                        double max_velocity, double start_time) {
    double L = length, T = duration;
    if (!(max_velocity >= L / T)) return -1;
    *profile = timed(TRAPEZOIDAL_PROFILE, duration, start_time);
    profile->length = length;
    if (max_velocity >= 2.0 * L / T) {
        profile->peak_velocity = 2.0 * L / T;
        profile->acceleration_time = T / 2.0;
    } else {
        profile->peak_velocity = max_velocity;
        double t_a = T - L / max_velocity;
        profile->acceleration_time = t_a > 0.0 ? t_a : 0.0;  /* max(0.0, t_a) */
    }
    double t_a = profile->acceleration_time;
    profile->acceleration = t_a > 0.0 ? profile->peak_velocity / t_a : INFINITY;
    return 0;
}

/* numpy.polynomial.polynomial.polyder(c, order), c of n coefficients, into out; the size. */
static int derivative(int n, const double *c, int order, double *out) {
    if (order >= n) {
        out[0] = c[0] * 0;
        return 1;
    }
    double work[LINE_MAX_COEFFICIENTS];
    memcpy(work, c, (size_t)n * sizeof *c);
    for (int i = 0; i < order; i++) {  /* der[j - 1] = j c[j], in place upwards */
        n = n - 1;
        for (int j = 1; j <= n; j++) work[j - 1] = j * work[j];
    }
    memcpy(out, work, (size_t)n * sizeof *work);
    return n;
}

PathProfile polynomial_profile(int count, const double *coefficients, double duration,
                               double start_time) {
    PathProfile profile = timed(POLYNOMIAL_PROFILE, duration, start_time);
    memcpy(profile.polynomials[0], coefficients, (size_t)count * sizeof *coefficients);
    profile.sizes[0] = count;
    for (int order = 1; order < 4; order++)
        profile.sizes[order] = derivative(count, coefficients, order, profile.polynomials[order]);
    return profile;
}

/* PolynomialProfile._horner: sum c_i x^i in numpy polyval's order of operations. */
static double horner(int n, const double *c, double x) {
    double value = c[n - 1] + x * 0.0;
    for (int i = n - 2; i >= 0; i--) value = c[i] + value * x;
    return value;
}

/* _local(elapsed) of each profile, elapsed = t - t0 in [0, T]. */
static PathValues local(const PathProfile *p, double elapsed) {
    double L = p->length, T = p->duration;
    switch (p->kind) {
    case CUBIC_PROFILE: {
        double tau = elapsed / T;
        return (PathValues){{L * (3.0 * power(tau, 2.0) - 2.0 * power(tau, 3.0)),
                             6.0 * L / T * (tau - power(tau, 2.0)),
                             6.0 * L / power(T, 2.0) * (1.0 - 2.0 * tau),
                             -12.0 * L / power(T, 3.0)}};
    }
    case TRAPEZOIDAL_PROFILE: {
        double t_a = p->acceleration_time, a = p->acceleration, v_p = p->peak_velocity;
        if (elapsed < t_a)
            return (PathValues){{0.5 * a * power(elapsed, 2.0), a * elapsed, a, 0.0}};
        if (elapsed <= T - t_a)
            return (PathValues){{v_p * (elapsed - 0.5 * t_a), v_p, 0.0, 0.0}};
        double remaining = T - elapsed;
        return (PathValues){{L - 0.5 * a * power(remaining, 2.0), a * remaining, -a, 0.0}};
    }
    default: {
        PathValues values;
        for (int k = 0; k < 4; k++)
            values.s[k] = horner(p->sizes[k], p->polynomials[k], elapsed);
        return values;
    }
    }
}

PathValues path_profile_evaluate(const PathProfile *profile, double t) {
    double elapsed = t - profile->start_time;
    if (elapsed < 0.0) return (PathValues){{local(profile, 0.0).s[0], 0.0, 0.0, 0.0}};
    if (elapsed > profile->duration)
        return (PathValues){{local(profile, profile->duration).s[0], 0.0, 0.0, 0.0}};
    return local(profile, elapsed);
}

/* _PathProfile.position(t): the path coordinate alone, min(max(t - t0, 0.0), T) as
 * Python's min and max choose. */
static double path_position(const PathProfile *profile, double t) {
    double elapsed = t - profile->start_time;
    if (0.0 > elapsed) elapsed = 0.0;
    if (profile->duration < elapsed) elapsed = profile->duration;
    if (profile->kind == POLYNOMIAL_PROFILE)
        return horner(profile->sizes[0], profile->polynomials[0], elapsed);
    return local(profile, elapsed).s[0];
}

int line_trajectory_make(LineTrajectory *line, const double start[LINE_COORDINATES],
                         const double direction[LINE_COORDINATES], PathProfile profile) {
    if (checks_unit_vector(LINE_COORDINATES, direction, line->direction) != 0) return -1;
    for (int i = 0; i < LINE_COORDINATES; i++) line->start[i] = start[i];
    line->profile = profile;
    return 0;
}

LineMotion line_trajectory_along(const LineTrajectory *line, PathValues path) {
    LineMotion motion;
    for (int i = 0; i < LINE_COORDINATES; i++) {
        double u = line->direction[i];
        motion.x[i] = line->start[i] + path.s[0] * u;
        motion.v[i] = path.s[1] * u;
        motion.a[i] = path.s[2] * u;
        motion.j[i] = path.s[3] * u;
    }
    return motion;
}

void line_trajectory_position(const LineTrajectory *line, double t,
                              double x[LINE_COORDINATES]) {
    double s = path_position(&line->profile, t);
    for (int i = 0; i < LINE_COORDINATES; i++) x[i] = line->start[i] + s * line->direction[i];
}

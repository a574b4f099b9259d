/*
 * Sinusoidal desired trajectory with virtual feedback (Ryu, Kwon & Hannaford, sec. 4):
 * the C twin of components/sine_trajectory.py, the same equations in the same order of
 * operations.
 *
 *     x_d(t) = offset + A sin(omega t + phase)
 *     v_d(t) = A omega cos(omega t + phase)
 *     a_d(t) = -A omega^2 sin(omega t + phase)
 *
 * The paper's experiment uses x_d = 0.1 sin(t). The source is an ideal flow source in the
 * network view: the controller output comes back to it as a virtual force f_fb, and the
 * meter accumulates f_fb (x_d(t + h) - x_d(t)) per step (f_fb held over the step).
 */
#ifndef MCOSIM_SINE_TRAJECTORY_H
#define MCOSIM_SINE_TRAJECTORY_H

#include "virtual_energy.h"

typedef struct {
    double amplitude;  /* A [m] (a negative value flips the sign of the motion) */
    double omega;      /* [rad/s], >= 0 */
    double phase;      /* [rad] */
    double offset;     /* [m] */
    VirtualEnergyMeter meter;  /* one coordinate: the energy delivered against f_fb */
} SineTrajectory;

typedef struct {
    double x, v, a;  /* x_d [m], v_d [m/s], a_d [m/s^2] */
} SineMotion;

/* The source of the parameters, its meter at E = 0. The Python component's checks
 * (finite values, omega >= 0) are the FMU's parameter ranges, checked before. */
void sine_trajectory_make(SineTrajectory *source, double amplitude, double omega, double phase,
                          double offset);

/* SineTrajectory.evaluate(t): (x_d, v_d, a_d) at time t [s]. */
SineMotion sine_trajectory_evaluate(const SineTrajectory *source, double t);

/* SineTrajectory.virtual_power(f_fb, t): f_fb v_d(t) into *power; 0, or -1 with the
 * meter's message in ``error`` (v_d not finite). */
int sine_trajectory_virtual_power(const SineTrajectory *source, double f_fb, double t,
                                  double *power, char *error, size_t size);

/* SineTrajectory.advance(f_fb, t, h): add f_fb (x_d(t + h) - x_d(t)) to the energy; 0, or
 * -1 with the meter's message in ``error`` (x_d not finite). */
int sine_trajectory_advance(SineTrajectory *source, double f_fb, double t, double h,
                            char *error, size_t size);

#endif

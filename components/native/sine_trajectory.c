/* The C twin of components/sine_trajectory.py (see sine_trajectory.h). */
#include <math.h>

#include "sine_trajectory.h"

void sine_trajectory_make(SineTrajectory *source, double amplitude, double omega, double phase,
                          double offset) {
    source->amplitude = amplitude;
    source->omega = omega;
    source->phase = phase;
    source->offset = offset;
    virtual_energy_meter_make(&source->meter);
}

SineMotion sine_trajectory_evaluate(const SineTrajectory *source, double t) {
    double angle = source->omega * t + source->phase;
    double s = sin(angle), c = cos(angle);
    double A = source->amplitude, w = source->omega;
    return (SineMotion){source->offset + A * s, A * w * c, -A * w * w * s};
}

int sine_trajectory_virtual_power(const SineTrajectory *source, double f_fb, double t,
                                  double *power, char *error, size_t size) {
    double v_d = sine_trajectory_evaluate(source, t).v;
    return virtual_energy_meter_power(1, &f_fb, &v_d, power, error, size);
}

int sine_trajectory_advance(SineTrajectory *source, double f_fb, double t, double h,
                            char *error, size_t size) {
    double before = sine_trajectory_evaluate(source, t).x;
    double after = sine_trajectory_evaluate(source, t + h).x;
    return virtual_energy_meter_advance(&source->meter, 1, &f_fb, &before, &after, error, size);
}

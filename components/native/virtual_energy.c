/* The C twin of VirtualEnergyMeter, components/line_trajectory.py (see
 * virtual_energy.h). */
#include "dense.h"
#include "virtual_energy.h"

void virtual_energy_meter_make(VirtualEnergyMeter *meter) {
    meter->energy = 0.0;
}

double virtual_energy_meter_power(int n, const double *force, const double *velocity) {
    double power;
    dense_multiply(1, n, force, velocity, &power);  /* float(f @ v) */
    return power;
}

double virtual_energy_meter_advance(VirtualEnergyMeter *meter, int n, const double *force,
                                    const double *x_before, const double *x_after) {
    double step[DENSE_MAX], work;
    for (int i = 0; i < n; i++) step[i] = x_after[i] - x_before[i];
    dense_multiply(1, n, force, step, &work);  /* float(f @ step) */
    meter->energy += work;
    return meter->energy;
}

/* The C twin of VirtualEnergyMeter, components/line_trajectory.py (see
 * virtual_energy.h). Its messages show a vector as block.h's Python list. */
#include <math.h>
#include <stdio.h>

#include "block.h"
#include "checks.h"
#include "dense.h"
#include "virtual_energy.h"

/* components/checks.py, finite_vector(value, label): 0, or -1 with its message. */
static int finite_vector(int n, const double *value, const char *label, char *error,
                         size_t size) {
    for (int i = 0; i < n; i++)
        if (!isfinite(value[i])) {
            char list[200];
            checks_list(n, value, block_repr, list, sizeof list);
            snprintf(error, size, "%s = %s is out of range: all components must be finite",
                     label, list);
            return -1;
        }
    return 0;
}

void virtual_energy_meter_make(VirtualEnergyMeter *meter) {
    meter->energy = 0.0;
}

int virtual_energy_meter_power(int n, const double *force, const double *velocity,
                               double *power, char *error, size_t size) {
    if (finite_vector(n, velocity, "velocity v_d", error, size) != 0) return -1;
    dense_multiply(1, n, force, velocity, power);  /* float(f @ v) */
    return 0;
}

int virtual_energy_meter_advance(VirtualEnergyMeter *meter, int n, const double *force,
                                 const double *x_before, const double *x_after, char *error,
                                 size_t size) {
    if (finite_vector(n, x_after, "x_after", error, size) != 0 ||
            finite_vector(n, x_before, "x_before", error, size) != 0)
        return -1;
    double step[DENSE_MAX], work;
    for (int i = 0; i < n; i++) step[i] = x_after[i] - x_before[i];
    dense_multiply(1, n, force, step, &work);  /* float(f @ step) */
    meter->energy += work;
    return 0;
}

/*
 * The virtual energy an ideal flow source (a trajectory generator) delivers against the
 * virtual feedback force f_fb (Ryu, Kwon & Hannaford, the network view): the C twin of
 * VirtualEnergyMeter in components/line_trajectory.py, shared by the sine and the line
 * trajectory sources.
 *
 *     P(t) = sum_i f_fb_i v_d_i
 *     E(t_{k+1}) = E(t_k) + f_fb(t_k) . (x_d(t_{k+1}) - x_d(t_k))
 *
 * the exact integral of P over a communication step with f_fb held (zero-order hold) and
 * x_d the exact source trajectory. The checks are the Python meter's: a velocity or a
 * position that is not finite is refused with its message (the FMUs check f_fb first,
 * as an input).
 */
#ifndef MCOSIM_VIRTUAL_ENERGY_H
#define MCOSIM_VIRTUAL_ENERGY_H

#include <stddef.h>

typedef struct {
    double energy;  /* E [J], 0 when the meter is made */
} VirtualEnergyMeter;

/* The meter of a new source: E = 0. */
void virtual_energy_meter_make(VirtualEnergyMeter *meter);

/* VirtualEnergyMeter.power: P = f_fb . v_d [W] over the n coordinates of the port into
 * *power; 0, or -1 with the Python meter's message in ``error`` for a v_d not finite. */
int virtual_energy_meter_power(int n, const double *force, const double *velocity,
                               double *power, char *error, size_t size);

/* VirtualEnergyMeter.advance: E += f_fb . (x_after - x_before); 0, or -1 with the
 * message in ``error`` for a position not finite (x_after checked first). */
int virtual_energy_meter_advance(VirtualEnergyMeter *meter, int n, const double *force,
                                 const double *x_before, const double *x_after, char *error,
                                 size_t size);

#endif

/*
 * The virtual energy an ideal flow source (a trajectory generator) delivers against the
 * virtual feedback force f_fb (Ryu, Kwon & Hannaford, the network view): the C twin of
 * VirtualEnergyMeter in components/line_trajectory.py, shared by the sine and the line
 * trajectory sources.
 */
#ifndef MCOSIM_VIRTUAL_ENERGY_H
#define MCOSIM_VIRTUAL_ENERGY_H

typedef struct {
    double energy;  /* E [J], 0 when the meter is made */
} VirtualEnergyMeter;

/* The meter of a new source: E = 0. */
void virtual_energy_meter_make(VirtualEnergyMeter *meter);

/* Virtual power P = f_fb . v_d [W] over the n coordinates of the port. */
double virtual_energy_meter_power(int n, const double *force, const double *velocity);

/* E(t_{k+1}) = E(t_k) + f_fb(t_k) . (x_d(t_{k+1}) - x_d(t_k)): the exact integral of P
 * over the step with f_fb held (zero-order hold); returns the new E [J]. */
double virtual_energy_meter_advance(VirtualEnergyMeter *meter, int n, const double *force,
                                    const double *x_before, const double *x_after);

#endif

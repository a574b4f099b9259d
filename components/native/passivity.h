/*
 * Time-domain passivity of a two-port (Ryu, Kwon & Hannaford, after Hannaford & Ryu 2002):
 * the C twin of the part of components/passivity.py that the FMU PassivityTwoPort uses
 * (TwoPortPassivity with the "load" convention at the right port, its _Bookkeeper,
 * pc_gain), the same equations in the same order of operations. Energies are dT times
 * the paper's W (see the Python module's docstring for the conventions).
 */
#ifndef MCOSIM_PASSIVITY_H
#define MCOSIM_PASSIVITY_H

/* The energy state of the PO and the PCs (components/passivity.py, _Bookkeeper). */
typedef struct {
    double observed;  /* PO of the network alone, eq. (2) */
    double after;     /* PO of the compound two-port, after the PCs */
    double dissipated_left, dissipated_right;  /* by each PC so far */
} PassivityBooks;

typedef struct {
    double dT;                      /* sampling period [s], > 0 */
    int series_left, series_right;  /* impedance causality (a series PC), else admittance */
    PassivityBooks books;
} TwoPortPassivity;

/* One sample (components/passivity.py, TwoPortResult: what the FMU reads of it). */
typedef struct {
    double f_left, f_right;  /* outer efforts: f_in + alpha v at an impedance port */
    double alpha_left, alpha_right;  /* series-PC resistances (0 at an admittance port) */
    double energy_observed, energy_after_pc;
    double dissipated_left, dissipated_right;
    double case_number;  /* CASE_NUMBERS: 1, 2, 3, 4.1, 4.2; 0 for "carry" */
} TwoPortSample;

/* TwoPortPassivity(dT, E0, left, right): the parameters are checked by the FMU's ranges
 * and choices (dT >= 1e-9, E0 >= 0), so nothing here can fail. */
void two_port_passivity_make(TwoPortPassivity *two_port, double dT, double E0,
                             int series_left, int series_right);

/* TwoPortPassivity.step: process one sample of finite port variables (eqs. 2-4). */
TwoPortSample two_port_passivity_step(TwoPortPassivity *two_port, double v_left,
                                      double v_right, double f_left_in, double f_right_in);

#endif

/*
 * Tip-position PD controller of the flexible link (Ryu, Kwon & Hannaford, sec. 4): the C
 * twin of components/tip_pd.py, the same equation in the same order of operations.
 */
#ifndef MCOSIM_TIP_PD_H
#define MCOSIM_TIP_PD_H

typedef struct {
    double Kp;  /* proportional gain [N m/m], finite and >= 0 */
    double Kd;  /* derivative gain [N m s/m], finite and >= 0 */
} TipPD;

/* TipPD.torque: tau = Kp (x_d - y) + Kd (v_d - v_e) [N m], from the desired tip position
 * and velocity x_d, v_d and the measured (noncollocated) y, v_e, all finite. */
double tip_pd_torque(const TipPD *pd, double x_d, double v_d, double y, double v_e);

#endif

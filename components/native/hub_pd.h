/*
 * Collocated hub PD controller of the flexible link (Ryu, Kwon & Hannaford, sec. 4): the
 * C twin of components/hub_pd.py, the same equations in the same order of operations.
 * The desired tip motion maps to a desired hub angle through the rigid-link relation
 * x = L theta; the feedback is the hub angle and rate, where the torque acts.
 */
#ifndef MCOSIM_HUB_PD_H
#define MCOSIM_HUB_PD_H

typedef struct {
    double Kp;  /* proportional gain [N m/rad], finite and >= 0 */
    double Kd;  /* derivative gain [N m s/rad], finite and >= 0 */
    double L;   /* link length [m], finite and > 0 */
} HubPD;

/* HubPD.hub_error: e = x_d / L - theta [rad]. */
double hub_pd_error(const HubPD *pd, double x_d, double theta);

/* HubPD.torque: tau = Kp (x_d / L - theta) + Kd (v_d / L - theta_dot) [N m], all inputs
 * finite. */
double hub_pd_torque(const HubPD *pd, double x_d, double v_d, double theta,
                     double theta_dot);

#endif

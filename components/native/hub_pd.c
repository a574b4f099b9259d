/* The C twin of components/hub_pd.py (see hub_pd.h). */
#include "hub_pd.h"

double hub_pd_error(const HubPD *pd, double x_d, double theta) {
    return x_d / pd->L - theta;
}

double hub_pd_torque(const HubPD *pd, double x_d, double v_d, double theta,
                     double theta_dot) {
    return pd->Kp * hub_pd_error(pd, x_d, theta) + pd->Kd * (v_d / pd->L - theta_dot);
}

/* The C twin of components/tip_pd.py (see tip_pd.h). */
#include "tip_pd.h"

double tip_pd_torque(const TipPD *pd, double x_d, double v_d, double y, double v_e) {
    return pd->Kp * (x_d - y) + pd->Kd * (v_d - v_e);
}

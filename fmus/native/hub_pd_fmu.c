/*
 * Native FMU HubPDController: the ports of fmus/hub_pd_fmu.py mapped onto
 * components/native/hub_pd.c (memoryless: no state, no advance). The component's checks
 * of Kp, Kd (finite, >= 0) and L (finite, > 0) are implied by the parameters' declared
 * ranges (L >= 1e-6), which the runtime checks before build in the Python build's words.
 */
#include "block.h"
#include "hub_pd.h"
#include "HubPDController_variables.h"

static const char *const INPUTS[] = {"x_d", "v_d", "theta", "theta_dot"};

static int build(Block *block) {
    HubPD *pd = block->state;
    pd->Kp = block_value(block, "Kp");
    pd->Kd = block_value(block, "Kd");
    pd->L = block_value(block, "L");
    return 0;
}

static int compute_outputs(Block *block) {
    double u[4];  /* x_d, v_d, theta, theta_dot */
    if (block_finite_inputs(block, INPUTS, 4, u) != 0) return -1;
    block_set(block, "tau", hub_pd_torque(block->state, u[0], u[1], u[2], u[3]));
    block_set(block, "error", hub_pd_error(block->state, u[0], u[2]));
    return 0;
}

const Model MODEL = {build, compute_outputs, NULL, NULL, sizeof(HubPD), 0, 1};

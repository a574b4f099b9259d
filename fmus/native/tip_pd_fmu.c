/*
 * Native FMU TipPDController: the ports of fmus/tip_pd_fmu.py mapped onto
 * components/native/tip_pd.c (memoryless: no state, no advance). The component's checks
 * of Kp and Kd (finite, >= 0) are the parameters' declared ranges, which the runtime
 * checks before build in the Python build's words.
 */
#include "block.h"
#include "tip_pd.h"
#include "TipPDController_variables.h"

static const char *const INPUTS[] = {"x_d", "v_d", "y", "v_e"};

static int build(Block *block) {
    TipPD *pd = block->state;
    pd->Kp = block_value(block, "Kp");
    pd->Kd = block_value(block, "Kd");
    return 0;
}

static int compute_outputs(Block *block) {
    double u[4];  /* x_d, v_d, y, v_e */
    if (block_finite_inputs(block, INPUTS, 4, u) != 0) return -1;
    block_set(block, "tau", tip_pd_torque(block->state, u[0], u[1], u[2], u[3]));
    block_set(block, "error", u[0] - u[2]);
    return 0;
}

const Model MODEL = {build, compute_outputs, NULL, NULL, sizeof(TipPD), 0, 1};

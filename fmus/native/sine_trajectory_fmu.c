/*
 * Native FMU SineTrajectory: the ports of fmus/sine_trajectory_fmu.py mapped onto
 * components/native/sine_trajectory.c. The source is stateful (its energy meter): the
 * step advances it with the virtual feedback f_fb held.
 */
#include <math.h>

#include "block.h"
#include "sine_trajectory.h"
#include "SineTrajectory_variables.h"

/* CosimBlock.finite_input("f_fb"): the input, or an error in the Python build's words. */
static int feedback(Block *block, double *f_fb) {
    return block_finite_inputs(block, (const char *const[]){"f_fb"}, 1, f_fb);
}

static int build(Block *block) {
    sine_trajectory_make(block->state, block_value(block, "amplitude"),
                         block_value(block, "omega"), block_value(block, "phase"),
                         block_value(block, "offset"));
    return 0;
}

static int compute_outputs(Block *block) {
    const SineTrajectory *source = block->state;
    SineMotion motion = sine_trajectory_evaluate(source, block->time);
    block_set(block, "x_d", motion.x);
    block_set(block, "v_d", motion.v);
    block_set(block, "a_d", motion.a);
    double f_fb, power;
    char error[400];
    if (feedback(block, &f_fb) != 0) return -1;
    if (sine_trajectory_virtual_power(source, f_fb, block->time, &power, error, sizeof error))
        return block_value_error(block, "%s", error);
    block_set(block, "virtual_power", power);
    block_set(block, "virtual_energy", source->meter.energy);
    return 0;
}

static int advance(Block *block, double t, double h) {
    double f_fb;
    char error[400];
    if (feedback(block, &f_fb) != 0) return -1;
    if (sine_trajectory_advance(block->state, f_fb, t, h, error, sizeof error) != 0)
        return block_value_error(block, "%s", error);
    return 0;
}

const Model MODEL = {build, compute_outputs, advance, NULL, sizeof(SineTrajectory), 0, 0};

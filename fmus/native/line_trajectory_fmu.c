/*
 * Native FMU LineTrajectory: the ports of fmus/line_trajectory_fmu.py mapped onto
 * components/native/line_trajectory.c (the profile of the integer parameter ``profile``:
 * 1 cubic, 2 trapezoidal, 3 polynomial of seven coefficients) and the virtual energy
 * meter of the source (its state: the step advances it with f_fb held).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "block.h"
#include "checks.h"
#include "line_trajectory.h"
#include "virtual_energy.h"
#include "LineTrajectory_variables.h"

enum { CUBIC = 1, TRAPEZOIDAL = 2, POLYNOMIAL = 3 };  /* the values of ``profile`` */
#define COEFFICIENTS 7  /* coefficient[1] .. coefficient[7] */

typedef struct {
    LineTrajectory trajectory;
    VirtualEnergyMeter meter;
} Source;

/* components/checks.py, _shown: %g where that is exact, else all digits (repr). */
static void shown(double number, char *out, size_t size) {
    snprintf(out, size, "%g", number);
    if (strtod(out, NULL) != number) block_repr(number, out, size);
}

static int profile_of(Block *block, PathProfile *profile) {
    double L = block_value(block, "length"), T = block_value(block, "duration");
    double t0 = block_value(block, "start_time");
    switch ((int)block_value(block, "profile")) {
    case CUBIC:
        *profile = cubic_profile(L, T, t0);
        return 0;
    case TRAPEZOIDAL: {
        double v_max = block_value(block, "max_velocity");
        if (trapezoidal_profile(profile, L, T, v_max, t0) == 0) return 0;
        char v[40];
        shown(v_max, v, sizeof v);
        return block_value_error(block, "max_velocity v_max = %s m/s is out of range: must be "
                                 "finite and >= L/T = %g m/s", v, L / T);
    }
    default: {
        double c[COEFFICIENTS];
        block_vector(block, "coefficient", COEFFICIENTS, c);
        *profile = polynomial_profile(COEFFICIENTS, c, T, t0);
        return 0;
    }
    }
}

static int build(Block *block) {
    Source *source = block->state;
    PathProfile profile;
    if (profile_of(block, &profile) != 0) return -1;
    double start[LINE_COORDINATES], u[LINE_COORDINATES];
    block_vector(block, "x_start", LINE_COORDINATES, start);
    block_vector(block, "direction", LINE_COORDINATES, u);
    if (line_trajectory_make(&source->trajectory, start, u, profile) != 0) {
        char list[200];
        checks_list(LINE_COORDINATES, u, block_repr, list, sizeof list);
        return block_value_error(block, "direction u = %s is out of range: its norm must be > "
                                 "%g", list, CHECKS_NORM_TOLERANCE);
    }
    virtual_energy_meter_make(&source->meter);
    return 0;
}

/* CosimBlock.finite_input("f_fb", 3). */
static int feedback(Block *block, double f_fb[LINE_COORDINATES]) {
    return block_finite_vector(block, "f_fb", LINE_COORDINATES, f_fb);
}

static int compute_outputs(Block *block) {
    const Source *source = block->state;
    PathValues path = path_profile_evaluate(&source->trajectory.profile, block->time);
    LineMotion motion = line_trajectory_along(&source->trajectory, path);
    block_set_vector(block, "x_d", LINE_COORDINATES, motion.x);
    block_set_vector(block, "v_d", LINE_COORDINATES, motion.v);
    block_set_vector(block, "a_d", LINE_COORDINATES, motion.a);
    block_set_vector(block, "j_d", LINE_COORDINATES, motion.j);
    block_set(block, "s", path.s[0]);
    block_set(block, "s_dot", path.s[1]);
    double f_fb[LINE_COORDINATES], power;
    char error[400];
    if (feedback(block, f_fb) != 0) return -1;
    if (virtual_energy_meter_power(LINE_COORDINATES, f_fb, motion.v, &power, error,
                                   sizeof error) != 0)
        return block_value_error(block, "%s", error);
    block_set(block, "virtual_power", power);
    block_set(block, "virtual_energy", source->meter.energy);
    return 0;
}

static int advance(Block *block, double t, double h) {
    Source *source = block->state;
    double before[LINE_COORDINATES], after[LINE_COORDINATES], f_fb[LINE_COORDINATES];
    line_trajectory_position(&source->trajectory, t, before);
    line_trajectory_position(&source->trajectory, t + h, after);
    char error[400];
    if (feedback(block, f_fb) != 0) return -1;
    if (virtual_energy_meter_advance(&source->meter, LINE_COORDINATES, f_fb, before, after,
                                     error, sizeof error) != 0)
        return block_value_error(block, "%s", error);
    return 0;
}

const Model MODEL = {build, compute_outputs, advance, NULL, sizeof(Source), 0, 0};

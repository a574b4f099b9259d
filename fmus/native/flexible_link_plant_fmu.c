/*
 * Native FMU FlexibleLinkPlant: the ports of fmus/flexible_link_plant_fmu.py mapped onto
 * components/native/flexible_link.c (hub torque in; hub and tip motion and the energy
 * out; the state advanced by the exact zero-order hold over each step).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "block.h"
#include "flexible_link.h"
#include "FlexibleLinkPlant_variables.h"

typedef struct {
    FlexibleLink link;
    double state[FLEXIBLE_LINK_MAX_STATES];
} Plant;

/* The checks of FlexibleLinkParameters that the FMU's closed ranges [0, inf] let
 * through: these must be > 0 (components/checks.py, real_number with strict=True). */
static const struct { const char *name, *unit; } POSITIVE[] = {
    {"EI", "N m^2"}, {"rhoA", "kg/m"}, {"L", "m"}, {"Ih", "kg m^2"}};

/* A number as components/checks.py, _shown, writes it: %g if that is exact, else repr. */
static void shown(double value, char *out, size_t size) {
    snprintf(out, size, "%g", value);
    if (strtod(out, NULL) != value) block_repr(value, out, size);
}

static int build(Block *block) {
    Plant *plant = block->state;
    for (size_t k = 0; k < sizeof POSITIVE / sizeof POSITIVE[0]; k++) {
        double value = block_value(block, POSITIVE[k].name);
        if (!(value > 0.0)) {
            char text[40], context[1024];
            shown(value, text, sizeof text);
            block_context(block, context, sizeof context);
            return block_invalid(block, "ValueError: %s = %s %s is out of range: must be "
                                 "finite and > 0 (%s)", POSITIVE[k].name, text,
                                 POSITIVE[k].unit, context);
        }
    }
    FlexibleLinkParameters p = {
        block_value(block, "EI"), block_value(block, "rhoA"), block_value(block, "L"),
        block_value(block, "Me"), block_value(block, "Je"), block_value(block, "Ih"),
        block_value(block, "zeta"), block_value(block, "hub_damping"),
        (int)block_value(block, "modes")};
    if (flexible_link_make(&plant->link, &p) != 0) {
        char context[1024];
        block_context(block, context, sizeof context);
        return block_invalid(block, "the assumed-modes model cannot be formed (%s)", context);
    }
    for (int i = 0; i < FLEXIBLE_LINK_MAX_STATES; i++) plant->state[i] = 0.0;  /* at rest */
    return 0;
}

/* fmus/block.py, finite_input("tau"). */
static int torque(Block *block, double *tau) {
    return block_finite_inputs(block, (const char *const[]){"tau"}, 1, tau);
}

/* A number as Python's format spec ``.<digits>g`` writes it (NaN without a sign). */
static void general(double value, int digits, char *out, size_t size) {
    if (isnan(value)) snprintf(out, size, "nan");
    else snprintf(out, size, "%.*g", digits, value);
}

static int advance(Block *block, double t, double h) {
    Plant *plant = block->state;
    FlexibleLink *link = &plant->link;
    double tau, next[FLEXIBLE_LINK_MAX_STATES], out[FLEXIBLE_LINK_OUTPUTS];
    if (torque(block, &tau) != 0) return -1;
    if (flexible_link_discretize(link, h) != 0) {
        char context[1024];
        block_context(block, context, sizeof context);
        return block_invalid(block, "the step h = %g s cannot be discretised (%s)", h, context);
    }
    flexible_link_step(link, plant->state, tau, next);
    flexible_link_outputs(link, next, out);
    int finite = 1;
    for (int i = 0; i < link->states; i++) finite = finite && isfinite(next[i]);
    double max_tip = block_value(block, "max_tip"), tip = out[3];
    if (!(finite && fabs(tip) <= max_tip)) {
        char when[40], where[40];
        general(t, 6, when, sizeof when);
        general(tip, 4, where, sizeof where);
        return block_invalid(block, "the link state diverged in the step from t = %s s: tip "
                             "position %s m beyond max_tip = %g m (an unstable loop)", when,
                             where, max_tip);
    }
    for (int i = 0; i < link->states; i++) plant->state[i] = next[i];
    return 0;
}

static int compute_outputs(Block *block) {
    Plant *plant = block->state;
    double tau, out[FLEXIBLE_LINK_OUTPUTS];
    static const char *const NAMES[FLEXIBLE_LINK_OUTPUTS] = {"theta", "theta_dot", "v_a", "y",
                                                            "v_e"};
    if (torque(block, &tau) != 0) return -1;
    flexible_link_outputs(&plant->link, plant->state, out);
    for (int i = 0; i < FLEXIBLE_LINK_OUTPUTS; i++) block_set(block, NAMES[i], out[i]);
    block_set(block, "energy", flexible_link_energy(&plant->link, plant->state));
    return 0;
}

const Model MODEL = {build, compute_outputs, advance, NULL, sizeof(Plant), 0, 0};

/*
 * Native FMU PassivityTwoPort: the ports of fmus/passivity_two_port_fmu.py mapped onto
 * components/native/passivity.c. One sample per communication step (commits_sample): the
 * sample at t_n is evaluated from the state after sample n-1 (``before``) into ``after``,
 * and the step from t_n makes it final. With pc = off only the observer runs.
 */
#include <math.h>
#include <string.h>

#include "block.h"
#include "passivity.h"
#include "PassivityTwoPort_variables.h"

typedef struct {
    TwoPortPassivity before, after;  /* the state after the last final sample; the current */
} TwoPort;

static const char *const INPUTS[] = {"v_left", "v_right", "f_left_in", "f_right_in"};

static int build(Block *block) {
    TwoPort *two_port = block->state;
    two_port_passivity_make(&two_port->before, block_value(block, "dT"),
                            block_value(block, "E0"),
                            strcmp(block_text(block, "left_causality"), "impedance") == 0,
                            strcmp(block_text(block, "right_causality"), "impedance") == 0);
    two_port->after = two_port->before;
    return 0;
}

static int compute_outputs(Block *block) {
    TwoPort *two_port = block->state;
    double u[4];
    if (block_finite_inputs(block, INPUTS, 4, u) != 0) return -1;
    two_port->after = two_port->before;
    TwoPortSample s = two_port_passivity_step(&two_port->after, u[0], u[1], u[2], u[3]);
    int on = strcmp(block_text(block, "pc"), "on") == 0;
    block_set(block, "f_left", on ? s.f_left : u[2]);
    block_set(block, "f_right", on ? s.f_right : u[3]);
    block_set(block, "E_observed", s.energy_observed);
    block_set(block, "E_after_pc", on ? s.energy_after_pc : s.energy_observed);
    block_set(block, "alpha_left", on ? s.alpha_left : 0.0);
    block_set(block, "alpha_right", on ? s.alpha_right : 0.0);
    block_set(block, "dissipated_left", on ? s.dissipated_left : 0.0);
    block_set(block, "dissipated_right", on ? s.dissipated_right : 0.0);
    block_set(block, "case", on ? s.case_number : 1.0);
    return 0;
}

static int advance(Block *block, double t, double h) {
    TwoPort *two_port = block->state;
    (void)t;
    if (block_check_sample_time(block, h, "dT", "PO/PC sample time") != 0) return -1;
    two_port->before = two_port->after;  /* the sample at t is final */
    return 0;
}

const Model MODEL = {build, compute_outputs, advance, NULL, sizeof(TwoPort), 1, 0};

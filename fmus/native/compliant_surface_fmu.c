/*
 * Native FMU CompliantSurface: the ports of fmus/compliant_surface_fmu.py mapped onto
 * components/native/compliant_surface.c (memoryless: no advance).
 */
#include <math.h>
#include <stdio.h>

#include "block.h"
#include "checks.h"
#include "compliant_surface.h"
#include "CompliantSurface_variables.h"

static int build(Block *block) {
    double normal[3], rest_point[3];
    block_vector(block, "n", 3, normal);
    block_vector(block, "x_o", 3, rest_point);
    if (compliant_surface_make(block->state, block_value(block, "k"), normal, rest_point,
                               block_value(block, "damping")) != 0) {
        char n[3 * 40];
        checks_list(3, normal, block_repr, n, sizeof n);
        return block_value_error(block, "normal n = %s is out of range: its norm must be > %g",
                                 n, CHECKS_NORM_TOLERANCE);
    }
    return 0;
}

static int compute_outputs(Block *block) {
    double x[3], v[3];
    if (block_finite_vector(block, "x", 3, x) != 0) return -1;
    if (block_finite_vector(block, "v", 3, v) != 0) return -1;
    Contact contact = compliant_surface_contact(block->state, x, v);
    block_set(block, "f[1]", contact.force[0]);
    block_set(block, "f[2]", contact.force[1]);
    block_set(block, "f[3]", contact.force[2]);
    block_set(block, "penetration", contact.penetration);
    block_set(block, "in_contact", contact.penetration > 0.0 ? 1.0 : 0.0);
    block_set(block, "power", contact.power);
    block_set(block, "stored_energy", contact.stored_energy);
    return 0;
}

const Model MODEL = {build, compute_outputs, NULL, NULL, sizeof(CompliantSurface), 0, 1};

/*
 * Native FMU CompliantSurface: the ports of fmus/compliant_surface_fmu.py mapped onto
 * components/native/compliant_surface.c (memoryless: no advance).
 */
#include <math.h>
#include <stdio.h>

#include "block.h"
#include "compliant_surface.h"
#include "CompliantSurface_variables.h"

static int vector(const Block *block, const char *name, double out[3]) {
    char element[32];
    for (int i = 0; i < 3; i++) {
        snprintf(element, sizeof element, "%s[%d]", name, i + 1);
        out[i] = block_value(block, element);
    }
    return isfinite(out[0]) && isfinite(out[1]) && isfinite(out[2]);
}

static int build(Block *block) {
    double normal[3], rest_point[3];
    vector(block, "n", normal);
    vector(block, "x_o", rest_point);
    if (compliant_surface_make(block->state, block_value(block, "k"), normal, rest_point,
                               block_value(block, "damping")) != 0) {
        char n[3][40], context[1024];
        for (int i = 0; i < 3; i++) block_repr(normal[i], n[i], sizeof n[i]);
        block_context(block, context, sizeof context);
        return block_invalid(block, "ValueError: normal n = [%s, %s, %s] is out of range: its "
                             "norm must be > %g (%s)", n[0], n[1], n[2],
                             COMPLIANT_SURFACE_NORM_TOLERANCE, context);
    }
    return 0;
}

static int compute_outputs(Block *block) {
    double x[3], v[3];
    if (!vector(block, "x", x)) return block_invalid(block, "input x is not finite");
    if (!vector(block, "v", v)) return block_invalid(block, "input v is not finite");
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

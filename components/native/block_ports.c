/* Port helpers of the native FMUs (see block_ports.h). */
#include <math.h>
#include <stdio.h>

#include "block_ports.h"

void ports_vector(const Block *block, const char *name, int n, double *out) {
    char element[64];
    for (int i = 0; i < n; i++) {
        snprintf(element, sizeof element, "%s[%d]", name, i + 1);
        out[i] = block_value(block, element);
    }
}

void ports_set_vector(Block *block, const char *name, int n, const double *values) {
    char element[64];
    for (int i = 0; i < n; i++) {
        snprintf(element, sizeof element, "%s[%d]", name, i + 1);
        block_set(block, element, values[i]);
    }
}

int ports_finite_input(Block *block, const char *name, int n, double *out) {
    ports_vector(block, name, n, out);
    for (int i = 0; i < n; i++)
        if (!isfinite(out[i])) return block_invalid(block, "input %s is not finite", name);
    return 0;
}

int ports_model_error(Block *block, const char *message) {
    char context[1024];
    block_context(block, context, sizeof context);
    return block_invalid(block, "%s (%s)", message, context);
}

/* The shared ports of the closed-chain FMUs (see closed_chain_ports.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "closed_chain_ports.h"

const char *const PORT_ACTUATORS[4] = {"T1", "T2", "F1", "F2"};
static const char *const ACTUATOR_NAMES[2][3] = {{"T1", "F1", "F2"}, {"T1", "T2", NULL}};

const char *ports_prefix(const MechanismKind *kind) {
    return kind == &TWO_RPR ? "twoRPR" : "fiveBar";
}

const char *const *ports_actuator_names(const MechanismKind *kind) {
    return ACTUATOR_NAMES[kind == &TWO_RPR ? 0 : 1];
}

void ports_rate_name(const char *name, char out[PORTS_NAME_SIZE]) {
    size_t length = strlen(name);
    memcpy(out, name, length);
    memcpy(out + length, "_dot", sizeof "_dot");
}

int ports_build_mechanism(Block *block, ClosedChainMechanism *mechanism) {
    const MechanismKind *kind = mechanism_kind(block_text(block, "mechanism"));
    double values[MECHANISM_MAX_PARAMETERS];
    char name[64], error[1024], message[1200];
    for (int i = 0; i < kind->parameter_count; i++) {
        snprintf(name, sizeof name, "%s.%s", ports_prefix(kind), kind->parameter_names[i]);
        values[i] = block_value(block, name);
    }
    if (mechanism_make(mechanism, kind, values, block_repr, error, sizeof error) == 0) return 0;
    snprintf(message, sizeof message, "ValueError: parameters %s.*: %s", ports_prefix(kind),
             error);
    return block_model_error(block, message);
}

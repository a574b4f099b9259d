/*
 * What the native closed-chain FMUs (ClosedChainPlant, SingularityRobustID) share: the
 * twin of fmus/closed_chain_ports.py (the mechanism from the parameters <prefix>.<name>,
 * the actuator ports).
 */
#ifndef MCOSIM_CLOSED_CHAIN_PORTS_H
#define MCOSIM_CLOSED_CHAIN_PORTS_H

#include "block.h"
#include "closed_chain_mechanism.h"

/* ACTUATOR_UNITS: the actuator ports of every mechanism, in their order. */
extern const char *const PORT_ACTUATORS[4];

/* PREFIX: "twoRPR" or "fiveBar". */
const char *ports_prefix(const MechanismKind *kind);

/* The mechanism's actuator_names, in actuator order. */
const char *const *ports_actuator_names(const MechanismKind *kind);

/* The longest port name of a joint or an actuator with its rate suffix and its zero. */
#define PORTS_NAME_SIZE 16

/* "<name>_dot": the port of the rate of the joint or actuator port ``name`` (named
 * without formatting: the ports are looked up every step). */
void ports_rate_name(const char *name, char out[PORTS_NAME_SIZE]);

/* build_mechanism: the mechanism of the parameters mechanism and <prefix>.*; 0, or -1
 * reported as the Python build reports the ValueError. */
int ports_build_mechanism(Block *block, ClosedChainMechanism *mechanism);

#endif

/*
 * The arm's payload (components/arm/payload.py, Payload) and the principal-moments check
 * it shares with the links (components/arm/parameters.py, principal_moments), with the
 * messages of the Python.
 */
#ifndef MCOSIM_ARM_PAYLOAD_H
#define MCOSIM_ARM_PAYLOAD_H

#include <stddef.h>

#include "checks.h"

/* principal_moments' physical check of three moments already finite and >= 0 (the
 * FMUs' parameter ranges): each at most the sum of the others (+ 1e-12 max(total, 1));
 * 0, or -1 with "<label>[i] = <value> kg m^2 is out of range: a principal moment must
 * not exceed the sum of the other two (<sum>)". */
int arm_principal_moments(const double moments[3], const char *label, Repr repr,
                          char *error, size_t size);

/* Payload(mass, com, inertia).parameters(): [m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy, Iyz,
 * Izz], the inertia tensor about the origin of E (parallel-axis theorem); 0, or -1 with
 * the message of Payload's check of the inertia (label "Payload.inertia"). */
int arm_payload_parameters(double mass, const double com[3], const double inertia[3],
                           double theta[10], Repr repr, char *error, size_t size);

#endif

/*
 * Inverse kinematics of the anthropomorphic arm: AnthropomorphicArm.inverse_kinematics
 * (components/arm/model.py) in the configuration the FMUs use (elbow "up", shoulder
 * "front"), with its WorkspaceError messages.
 */
#ifndef MCOSIM_ARM_INVERSE_KINEMATICS_H
#define MCOSIM_ARM_INVERSE_KINEMATICS_H

#include <stddef.h>

#include "arm_model.h"
#include "checks.h"

/* The joint positions (each in (-pi, pi]) that put the wrist point at the finite x,
 * elbow up, q1 = atan2(y, x); with max_condition > 0, the Jacobian condition number at
 * the solution must not exceed it (0: no bound). 0, or -1 with the WorkspaceError's
 * message: x on the joint-1 axis, out of reach, or too close to a singularity. */
int arm_inverse_kinematics(const ArmModel *arm, const double x[3], double max_condition,
                           double q[3], Repr repr, char *error, size_t size);

#endif

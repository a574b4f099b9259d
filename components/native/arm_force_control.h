/*
 * The anthropomorphic arm as PassivityForceController's arm (force_control.h,
 * ForceControlArm): the functions of the arm's C twin (arm_model.h, arm_generated.h)
 * that the controller calls (components/force_control.py, arm_nominal and its links).
 */
#ifndef MCOSIM_ARM_FORCE_CONTROL_H
#define MCOSIM_ARM_FORCE_CONTROL_H

#include "arm_model.h"
#include "force_control.h"

/* The arm as PassivityForceController sees it, over ``arm`` (which must outlive it): its
 * kinematics and payload regressor, and its dynamics, which are those of the links alone
 * when ``arm`` has no payload (the controller's arm.without_payload()). */
ForceControlArm arm_force_control(const ArmModel *arm);

#endif

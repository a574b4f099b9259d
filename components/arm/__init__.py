"""3-DOF anthropomorphic arm (first three joints of an industrial arm, zero shoulder
offsets) for the passivity-based force control study of Siciliano and Villani (1996):
kinematics, joint-space dynamics with viscous and static friction, a payload at the end
effector with its 10-parameter regressor, and a fixed-step integrator.

Modules: :mod:`.parameters` (the data set and its sources), :mod:`.payload`,
:mod:`.model`, :mod:`.derive_arm` (sympy, development time only) and
:mod:`.arm_generated` (its output, plain ``math``/numpy).
"""
from .model import AnthropomorphicArm, WorkspaceError
from .parameters import TASK_CONDITION_BOUND, ArmParameters, uniform_cylinder
from .payload import PAYLOAD_PARAMETER_NAMES, Payload

__all__ = ["AnthropomorphicArm", "ArmParameters", "Payload", "WorkspaceError",
           "TASK_CONDITION_BOUND", "PAYLOAD_PARAMETER_NAMES", "uniform_cylinder"]

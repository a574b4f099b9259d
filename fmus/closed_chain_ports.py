"""Port declarations shared by the closed-chain FMUs (plant and inverse dynamics).

Both FMUs serve every mechanism of :mod:`components.closed_chain.mechanisms`, chosen by
the parameter ``mechanism``. Their ports are the union of the mechanisms' named
coordinates, each with its own unit; a mechanism uses the ones it has (the 2-RPR: joints
``theta1 zeta1 theta2 zeta2 theta3``, actuators ``T1 F1 F2``; the five-bar: joints
``theta1 .. theta4``, actuators ``T1 T2``), the others stay zero. The data of each
mechanism are parameters named ``<prefix>.<name>`` (``twoRPR.m1``, ``fiveBar.r1``: FMI
names cannot start with a digit).
"""
import math
from functools import lru_cache

from components.closed_chain.mechanisms import MECHANISMS, make_mechanism, parameter_defaults

JOINT_UNITS = {"theta1": "rad", "theta2": "rad", "theta3": "rad", "theta4": "rad",
               "zeta1": "m", "zeta2": "m"}
RATE_UNITS = {"rad": "rad/s", "m": "m/s", "N.m": "N.m/s", "N": "N/s"}
ACTUATOR_UNITS = {"T1": "N.m", "T2": "N.m", "F1": "N", "F2": "N"}
DATA_UNITS = {"kg": ("m1", "m2", "m3", "m4", "m5", "mP"),
              "kg.m2": ("I1", "I2", "I3", "I4", "I5"),
              "rad": ("alpha", "beta"),
              "m/s2": ("gravity",)}
PREFIX = {"2rpr": "twoRPR", "fivebar": "fiveBar"}
#: Number of ``singular[i]`` / ``singularity_measure[i]`` ports: the most drive
#: singularities (factors of ``det A``) of any mechanism.
SINGULARITY_COUNT = max(len(model.drive_singularities) for model, _ in MECHANISMS.values())


@lru_cache(maxsize=None)
def rate_names(names: tuple) -> tuple:
    """The rate ports ``<name>_dot`` of the coordinates or actuators ``names``."""
    return tuple(f"{name}_dot" for name in names)


def data_unit(name: str) -> str:
    for unit, names in DATA_UNITS.items():
        if name in names:
            return unit
    return "m"


def declare_mechanism_parameters(slave) -> None:
    """``mechanism`` and every mechanism's data as parameters ``<prefix>.<name>``."""
    slave.choice_parameter("mechanism", "2rpr", "Closed-chain mechanism", tuple(MECHANISMS))
    for mechanism in MECHANISMS:
        for name, default in parameter_defaults(mechanism).items():
            bounds = (-2 * math.pi, 2 * math.pi) if data_unit(name) == "rad" else (0.0, math.inf)
            slave.parameter(f"{PREFIX[mechanism]}.{name}", default, data_unit(name),
                            f"{mechanism} data: {name}", *bounds)


def build_mechanism(slave):
    """The mechanism chosen by the slave's parameters."""
    mechanism = slave.v["mechanism"]
    values = {name: slave.v[f"{PREFIX[mechanism]}.{name}"] for name in parameter_defaults(mechanism)}
    try:
        return make_mechanism(mechanism, values)
    except ValueError as error:
        raise ValueError(f"parameters {PREFIX[mechanism]}.*: {error}") from None


def declare_singularity_ports(slave, depends_on=()) -> None:
    """``singular[i]`` and ``singularity_measure[i]``: every drive singularity of the
    mechanisms (``det A = det_a_scale * prod mu_i``), numbered per mechanism; the
    descriptions state each mechanism's condition ``i``. Unused numbers stay zero."""
    for i in range(SINGULARITY_COUNT):
        cases = "; ".join(f"{name}: {model.drive_singularities[i].condition}"
                          for name, (model, _) in MECHANISMS.items()
                          if i < len(model.drive_singularities))
        measures = "; ".join(f"{name}: {model.drive_singularities[i].measure}"
                             for name, (model, _) in MECHANISMS.items()
                             if i < len(model.drive_singularities))
        slave.output(f"singular[{i + 1}]", "1",
                     f"1 while drive singularity {i + 1} is detected, |measure| <= sin(eps) "
                     f"({cases})", depends_on=depends_on)
        slave.output(f"singularity_measure[{i + 1}]", "1",
                     f"Measure of drive singularity {i + 1}, zero there ({measures})",
                     depends_on=depends_on)


def declare_actuator_ports(slave, causality: str, depends_on=()) -> None:
    """Actuator forces and their rates, as inputs or outputs."""
    for name, unit in ACTUATOR_UNITS.items():
        for port, port_unit, text in ((name, unit, "actuator force/torque"),
                                      (f"{name}_dot", RATE_UNITS[unit], "rate of")):
            description = (f"{text} {name}" if port == name else f"{text} {name} (first-order "
                           f"hold; 0 = zero-order hold)")
            if causality == "input":
                slave.input(port, 0.0, port_unit, description)
            else:
                slave.output(port, port_unit, description, depends_on=depends_on)

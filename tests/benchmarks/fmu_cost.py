"""Cost per step of each of our pythonfmu FMUs, against the pythonfmu floor plus its model's
own numerics.

Run with ``python tests/benchmarks/fmu_cost.py [--batch-ms T] [--repeats R] [--fmi 2 3]
[--fmu NAME ...] [--json FILE]`` (not collected by pytest; about 3 minutes). Issue 17 asks of every Python FMU: cost <= 2 x
floor + numerics, i.e. the ratio (cost - numerics) / floor at most 2. Per FMU and FMI
version (2.0 built with pythonfmu, 3.0 with pythonfmu3):

floor
    the same loop as the cost (below) on a do-nothing FMU of the same library
    (``noop_fmu.py``, one input and one output, as ``run.py`` measures the floor; for FMI
    3.0 :data:`NOOP3`, its twin);
cost
    one batched set of every real input (its start value, or :data:`SCENARIO_INPUTS`; the
    first input varied a little each step, so that nothing is cached), a doStep at the
    FMU's sample time ``dT`` (else 1 ms) and one batched get of every real output, through
    the same ctypes functions;
numerics
    what the FMU's step asks of its component (:data:`NUMERICS`: the calls its script's
    ``compute_outputs`` and ``advance`` make, on the component its ``build_component``
    made for the default parameters), called straight from Python with the same inputs,
    already as the floats and arrays the component takes: no FMI, no ports.

Printed per FMU and version: the floor, the numerics, the cost, the ratio and pass/fail,
and where ``cost - numerics`` goes: the adapter's Python (``adapter``: the same steps on
the FMU's class from the source tree, its FMI callbacks called straight from Python,
minus the numerics) and the FMI path (``FMI path``: the cost minus that; the floor is the
FMI path of a do-nothing FMU).

The costs are not additive: a model's numerics run inside an FMU step slow the FMI
library's call path and the numerics themselves (caches; measured: a do-nothing FMU costs
7.3 us a step doing nothing, 11.6 us with one 5x5 ``numpy.linalg.solve`` a step, 28.6 us
with 60, beyond the solves). So "the floor plus the model's numerics" is also measured as
one thing: ``loaded``, the cost of a do-nothing FMU whose step runs the model's numerics
(:data:`LOADED_NOOP`, the same library and FMI version), printed as ``floor at load``
(``loaded - numerics``). The criterion then reads ``cost <= loaded + floor``: the adapter
adds at most one floor to the leanest FMU of its library doing the same work, printed as
``cost - loaded`` and ``1 + (cost - loaded) / floor`` (at most 2). Where the do-nothing
FMU's ``floor at load`` is itself above two floors (``literal: no``), no adapter can meet
the criterion as first written.

Each figure is the CPU time of this thread (``time.thread_time``: on a shared machine the
wall clock also counts the time other processes hold the cores), the best of ``R``
runs of about ``T`` ms (9 of 20 ms by default; see :func:`best_of`), the runs of an FMU's
figures interleaved; all measured in this one run.
"""
from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1]))

from run import build_noop  # noqa: E402

import fmus  # noqa: E402
from orchestrator.build.fmu_build import ensure_fmus  # noqa: E402
from orchestrator.core.binding import open_instance  # noqa: E402
from orchestrator.core.fmu_interface import FmuInterface  # noqa: E402

#: The criterion of issue 17: (cost - numerics) / floor at most this.
LIMIT = 2.0
#: Steps of the warm-up run, and the fewest steps of a timed run.
WARM_UP, MIN_STEPS = 20, 30

#: The FMI 3.0 twin of ``noop_fmu.py`` (pythonfmu3; FMI 3.0 requires the independent
#: variable ``time``).
NOOP3 = '''from pythonfmu3 import Fmi3Causality, Fmi3Slave, Fmi3Variability, Float64


class Noop(Fmi3Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.time = 0.0
        self.u = 0.0
        self.y = 0.0
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous))
        self.register_variable(Float64("u", causality=Fmi3Causality.input))
        self.register_variable(Float64("y", causality=Fmi3Causality.output))

    def do_step(self, current_time, step_size):
        self.y = self.u
        return True
'''

#: A do-nothing FMU whose step also runs a model's numerics (``WORK``, set by
#: :func:`measure` in the FMU's module, which lives in this process): the floor at the
#: load of that model, per FMI version. One instance each, whatever the model.
def _loaded(source: str, first_import: str) -> str:
    """``source`` (a do-nothing FMU) whose step first calls ``WORK``, the numerics of one
    step of a model (set by this benchmark)."""
    return (source.replace(first_import, "WORK = None  # the numerics of one step of a "
                                         "model (fmu_cost.py sets it)\n" + first_import, 1)
            .replace("        self.y = self.u\n", "        WORK()\n        self.y = self.u\n"))


LOADED_NOOP = {
    2: ("loaded_noop2", _loaded((HERE / "noop_fmu.py").read_text(), "from pythonfmu import")),
    3: ("loaded_noop3", _loaded(NOOP3, "from pythonfmu3 import"))}

#: Inputs of a scenario-like step where the start values would take a trivial branch:
#: the surface penetrated by 1 mm (surface-probe's contact).
SCENARIO_INPUTS = {"CompliantSurface": {"x[1]": 1.001}}


def build_noop3(folder: Path) -> Path:
    return build_script(folder, "noop3_fmu", NOOP3, 3)


def build_script(folder: Path, module: str, text: str, fmi_version: int) -> Path:
    """Build the slave script ``text`` (module ``module``) into ``folder/Noop.fmu``."""
    folder.mkdir(parents=True, exist_ok=True)
    script = folder / f"{module}.py"
    script.write_text(text)
    subprocess.run([sys.executable, "-m", "pythonfmu" if fmi_version == 2 else "pythonfmu3",
                    "build", "-f", str(script), "-d", str(folder), "--no-external-tool"],
                   check=True, capture_output=True)
    return folder / "Noop.fmu"


# ---------------------------------------------------------------------- cost through FMI
class FmiSteps:
    """Batches of set + doStep + get of every real input and output of one FMU instance
    (see the module docstring), timed: ``run()`` is the microseconds per step of the next
    ``steps`` steps; :meth:`close` checks that no call failed and frees the instance."""

    def __init__(self, path: Path, name: str, steps: int = WARM_UP):
        interface = FmuInterface.read(path)
        ports = interface.ports.values()
        inputs = [p.name for p in ports if p.causality == "input" and p.type == "Real"]
        outputs = [p.name for p in ports if p.causality == "output" and p.type == "Real"]
        self.name, self.steps, self.k = name, steps, 0
        self.sample = next((float(p.start) for p in ports if p.name == "dT"), 1e-3)
        self.instance = instance = open_instance("measured", interface)
        instance.instantiate(0.0, None)
        instance.enter_initialization_mode()
        instance.exit_initialization_mode()
        self.u, self.y = instance.transfer(inputs), instance.transfer(outputs)
        given = SCENARIO_INPUTS.get(name, {})
        self.starts = np.array([given.get(n, float(interface.ports[n].start or 0.0))
                                for n in inputs])

    def run(self) -> float:
        instance, u, y, starts, h = self.instance, self.u, self.y, self.starts, self.sample
        set_real, do_step, get_real = instance._set_real, instance._do_step, instance._get_real
        component, tail, first = instance._component, instance._step_tail, self.k
        start = time.thread_time()
        for k in range(first, first + self.steps):
            if starts.size:
                u.values[:] = starts
                u.values[0] = starts[0] + 1e-6 * math.sin(k)
            set_real(*u.arguments)
            do_step(component, k * h, h, 1, *tail)
            get_real(*y.arguments)
        elapsed = time.thread_time() - start
        self.k = first + self.steps
        return elapsed / self.steps * 1e6

    def close(self) -> None:
        try:
            self.instance.do_step(self.k * self.sample, self.sample)  # raises if it failed
            if self.instance.errors_logged:
                raise RuntimeError(f"{self.name} logged {self.instance.errors_logged} error(s)")
        finally:
            self.instance.close()


class PythonSteps:
    """The same steps as :class:`FmiSteps` on an instance of the FMU's class from the
    source tree, its FMI callbacks called straight from Python (``set_real``,
    ``do_step``, ``get_real``): what the adapter's Python costs without the FMI path."""

    def __init__(self, name: str, steps: int = WARM_UP):
        self.block = block = source_block(name)
        references = {var.name: reference for reference, var in block.vars.items()}
        self.inputs = [references[n] for n in block._inputs]
        self.outputs = [references[n] for n in block._outputs]
        given = SCENARIO_INPUTS.get(name, {})
        self.starts = [float(given.get(n, block.v[n])) for n in block._inputs]
        self.sample = float(block.v.get("dT", 1e-3))
        self.name, self.steps, self.k = name, steps, 0

    def run(self) -> float:
        block, inputs, outputs, starts, h = (self.block, self.inputs, self.outputs,
                                             self.starts, self.sample)
        set_real, do_step, get_real = block.set_real, block.do_step, block.get_real
        first = self.k
        start = time.thread_time()
        for k in range(first, first + self.steps):
            values = list(starts)
            if values:
                values[0] = starts[0] + 1e-6 * math.sin(k)
            set_real(inputs, values)
            do_step(k * h, h)
            get_real(outputs)
        elapsed = time.thread_time() - start
        self.k = first + self.steps
        if block.failure is not None:
            raise RuntimeError(f"{self.name}: {block.failure}")
        return elapsed / self.steps * 1e6


# ---------------------------------------------------------------------- numerics alone
def _surface(block, u, h):
    model = block.model
    return lambda t: model.contact(u["x"], u["v"])


def _line(block, u, h):
    trajectory, meter = block.trajectory, block.meter
    evaluated = [block.evaluated_at, block.motion[0]]  # the time and x_d evaluated last

    def step(t):
        x_before = evaluated[1] if evaluated[0] == t != 0.0 else trajectory.position(t)
        x_d, v_d, a_d, j_d = trajectory.along(trajectory.profile.evaluate(t + h))
        meter.advance(u["f_fb"], x_before, x_d)
        meter.power(u["f_fb"], v_d)
        evaluated[:] = t + h, x_d
    return step


def _closed_chain_plant(block, u, h):
    mech, dynamics, substeps = block.mechanism, block.dynamics, block.v["substeps"]
    state = [block.eta, block.eta_d]

    def step(t):
        force = np.array([u[n] for n in mech.actuator_names])
        rate = np.array([u[f"{n}_dot"] for n in mech.actuator_names])
        eta, eta_d = dynamics.step(state[0], state[1], t, h, force, rate, substeps=substeps)
        mech.stroke_violations(eta)
        state[:] = eta, eta_d
        jacobian = mech.jacobian(eta)
        mech.task(eta), mech.gamma_p(eta, jacobian) @ eta_d, mech.closure(eta)
        mech.det_a(eta, jacobian), mech.singularity_angle(eta)
    return step


def _inverse_dynamics(block, u, h):
    from components.closed_chain.inverse_dynamics import inverse_dynamics
    mech, v, guess = block.mechanism, block.v, [None]
    planar = len(mech.task_names) == 3

    def step(t):
        task = [np.append(u[n], v["phi"] if n == "x_d" else 0.0) if planar else u[n]
                for n in ("x_d", "v_d", "a_d", "j_d")]
        motion = mech.inverse_kinematics(*task, guess=guess[0])
        inverse_dynamics(mech, *motion, eps=v["eps"], mode=v["mode"])
        guess[0] = motion[0]
    return step


def _flexible_link(block, u, h):
    link, state = block.link, [block.state]

    def step(t):
        state[0] = link.step(state[0], u["tau"], h)
        link.tip_position(state[0]), link.outputs(state[0]), link.energy(state[0])
    return step


def _tip_pd(block, u, h):
    torque = block.controller.torque
    return lambda t: torque(u["x_d"], u["v_d"], u["y"], u["v_e"])


def _hub_pd(block, u, h):
    controller = block.controller

    def step(t):
        controller.torque(u["x_d"], u["v_d"], u["theta"], u["theta_dot"])
        controller.hub_error(u["x_d"], u["theta"])
    return step


def _two_port(block, u, h):
    names, state = ("v_left", "v_right", "f_left_in", "f_right_in"), [block.before]

    def step(t):
        inputs = [u[n] for n in names]
        after = state[0].copy()
        after.step(*inputs)  # the sample at t, from the inputs set
        state[0] = after  # committed
        state[0].copy().step(*inputs)  # the outputs at t + h, inputs held
    return step


def _sine(block, u, h):
    model = block.model

    def step(t):
        model.evaluate(t), model.virtual_power(u["f_fb"], t), model.advance(u["f_fb"], t, h)
    return step


def _arm(block, u, h):
    arm, substeps, state = block.arm, block.v["substeps"], [block.q, block.q_dot]

    def step(t):
        motion = arm.advance(state[0], state[1], u["tau"].tolist(), u["f_ext"].tolist(), h,
                             substeps)
        q, q_dot = state[:] = motion[:3], motion[3:]
        arm.task_motion(q, q_dot)
    return step


def _force_controller(block, u, h):
    controller, limit = block.controller, block.v["max_condition_number"]
    names = ("q", "q_dot", "f", "x_d", "v_d", "a_d")

    def step(t):
        values = [u[n] for n in names]
        controller.arm.inverse_kinematics(values[3], max_condition=limit)
        measurement = controller.measure(*values, fd=u["f_d"], checked=True)
        output, pending = controller.sample(measurement)  # the sample at t
        controller.commit(pending)
        controller.sample(measurement)  # the outputs at t + h, inputs held
    return step


#: For each FMU, ``make(block, inputs, h)``: the function of ``t`` that makes its
#: script's component calls of one step (``compute_outputs`` and ``advance``) for the
#: inputs ``inputs`` (name: float, or array for a vector input ``x[1..n]``, read at each
#: call: :class:`NumericsSteps` varies the first as :class:`FmiSteps` does). A block that
#: commits a sample (the two-port, the force controller) evaluates twice a step in this
#: order, as FMI requires: the sample at ``t`` from the inputs just set (which the step
#: commits) and the outputs at ``t + h`` with those inputs held (which the get reads).
NUMERICS = {"CompliantSurface": _surface, "LineTrajectory": _line,
            "ClosedChainPlant": _closed_chain_plant, "SingularityRobustID": _inverse_dynamics,
            "FlexibleLinkPlant": _flexible_link, "TipPDController": _tip_pd,
            "HubPDController": _hub_pd, "PassivityTwoPort": _two_port, "SineTrajectory": _sine,
            "AnthropomorphicArm": _arm, "PassivityForceController": _force_controller}


def source_block(name: str):
    """An instance of the FMU's class from the source tree, with its component built for
    the default parameters (in initialisation, as an FMI host would leave it)."""
    script = fmus.FMU_SCRIPTS[name][:-len(".py")]
    block = getattr(importlib.import_module(f"fmus.{script}"), name)(instance_name="numerics")
    block.setup_experiment(0.0)
    block.enter_initialization_mode()
    block.exit_initialization_mode()
    if block.failure is not None:
        raise RuntimeError(block.failure)
    return block


class NumericsSteps:
    """Batches of the component calls of one step of ``name`` (see :data:`NUMERICS`),
    timed like :class:`FmiSteps`."""

    def __init__(self, name: str, steps: int = WARM_UP):
        block = source_block(name)
        given = SCENARIO_INPUTS.get(name, {})
        inputs = {}
        for n in block._inputs:
            vector, _, _ = n.partition("[")
            value = given.get(n, block.v[n])
            if vector != n:
                inputs.setdefault(vector, []).append(value)
            else:
                inputs[n] = value
        self.inputs = {n: np.array(v) if isinstance(v, list) else v for n, v in inputs.items()}
        self.first = block._inputs[0].partition("[")[0]  # varied like FmiSteps' first input
        self.start = given.get(block._inputs[0], block.v[block._inputs[0]])
        self.h = block.v.get("dT", 1e-3)
        self.step = NUMERICS[name](block, self.inputs, self.h)
        self.steps, self.k = steps, 0
        self.vector = (self.inputs[self.first]
                       if isinstance(self.inputs[self.first], np.ndarray) else None)

    def one(self, k: int) -> None:
        """Step ``k``: its inputs (the first varied), then its numerics."""
        if self.vector is not None:
            self.vector[0] = self.start + 1e-6 * math.sin(k)
        else:
            self.inputs[self.first] = self.start + 1e-6 * math.sin(k)
        self.step(k * self.h)

    def next(self) -> None:
        """The next step (:meth:`one`), for the loaded floor's FMU."""
        self.one(self.k)
        self.k += 1

    def run(self) -> float:
        one, first = self.one, self.k
        start = time.thread_time()
        for k in range(first, first + self.steps):
            one(k)
        elapsed = time.thread_time() - start
        self.k = first + self.steps
        return elapsed / self.steps * 1e6


# ---------------------------------------------------------------------- report
def measure(fmi_versions, batch_us: float, repeats: int, names=None) -> dict:
    """Every figure of the report: per FMI version the floor, per FMU its numerics, its
    adapter's Python, its cost and the floor at its load in each version, the runs of
    each FMU's figures interleaved (so that a change of the machine's load shifts them
    alike). The floor's runs are interleaved with every FMU's, and its figure is the
    least of them (a single disturbed measurement of it would skew every ratio)."""
    load = os.getloadavg()
    names = list(fmus.FMU_SCRIPTS) if names is None else names
    paths = {version: ensure_fmus(names, fmi_version=version) for version in fmi_versions}
    measured = []
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        noop = {2: build_noop, 3: build_noop3}
        floor, loaded, work = {}, {}, {}
        for version in fmi_versions:
            (folder / f"fmi{version}").mkdir()
            floor[version] = FmiSteps(noop[version](folder / f"fmi{version}"), "Noop")
            module, text = LOADED_NOOP[version]
            loaded[version] = FmiSteps(build_script(folder / module, module, text, version),
                                       "Noop")
            work[version] = sys.modules[module]  # the loaded FMU's slave module
        kept = tuple(loaded.values()) + tuple(floor.values())
        try:
            for name in names:
                for version in fmi_versions:
                    work[version].WORK = NumericsSteps(name).next
                numerics, python, *rest = best_of(
                    [NumericsSteps(name), PythonSteps(name)]
                    + [FmiSteps(paths[version][name], name) for version in fmi_versions]
                    + [loaded[version] for version in fmi_versions]
                    + [floor[version] for version in fmi_versions], repeats, batch_us,
                    keep=kept)
                count = len(fmi_versions)
                measured.append((name, numerics, python, rest[:count], rest[count:2 * count],
                                 rest[2 * count:]))
        finally:
            for runner in kept:
                runner.close()
    floors = {version: min(row[5][i] for row in measured)
              for i, version in enumerate(fmi_versions)}
    rows = []
    for name, numerics, python, costs, at_loads, _ in measured:
        for version, cost, at_load in zip(fmi_versions, costs, at_loads):
            ratio = (cost - numerics) / floors[version]
            ratio_loaded = 1.0 + (cost - at_load) / floors[version]
            rows.append({"fmu": name, "fmi": f"{version}.0", "floor_us": floors[version],
                         "numerics_us": numerics, "python_us": python, "cost_us": cost,
                         "ratio": ratio, "pass": ratio <= LIMIT,
                         "loaded_us": at_load, "floor_at_load_us": at_load - numerics,
                         "literal_feasible": at_load - numerics <= LIMIT * floors[version],
                         "over_loaded_us": cost - at_load, "ratio_loaded": ratio_loaded,
                         "pass_loaded": ratio_loaded <= LIMIT})
    return {"machine": {"cpu": _cpu(), "cores": os.cpu_count(), "python": platform.python_version(),
                        "load_before": load, "load_after": None},
            "batch_us": batch_us, "repeats": repeats, "limit": LIMIT, "rows": rows}


def best_of(runners, repeats: int, batch_us: float, keep=()) -> list:
    """The best (least) figure of each runner over ``repeats`` rounds, one run of every
    runner a round, after one warm-up run of :data:`WARM_UP` steps each (first-step work,
    caches); a run is as many steps as take about ``batch_us`` microseconds in the
    slowest runner (at least :data:`MIN_STEPS`), all runners the same number, so that
    their states stay alike. The FMI instances are closed (and checked) at the end, but
    those in ``keep``."""
    try:
        for runner in runners:
            runner.steps = WARM_UP
        slowest = max(runner.run() for runner in runners)
        for runner in runners:
            runner.steps = max(MIN_STEPS, int(batch_us / slowest))
        figures = [[runner.run() for runner in runners] for _ in range(repeats)]
        return [min(column) for column in zip(*figures)]
    finally:
        for runner in runners:
            if isinstance(runner, FmiSteps) and runner not in keep:
                runner.close()


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch-ms", type=float, default=20.0,
                        help="CPU time of one timed run of an FMU's steps (default 20 ms)")
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--fmi", type=int, nargs="+", default=[2, 3], choices=(2, 3))
    parser.add_argument("--fmu", nargs="+", choices=list(fmus.FMU_SCRIPTS),
                        help="only these FMUs (default: all)")
    parser.add_argument("--json", type=Path, help="also write the figures to this file")
    args = parser.parse_args(argv)
    report = measure(args.fmi, 1e3 * args.batch_ms, args.repeats, args.fmu)
    report["machine"]["load_after"] = os.getloadavg()
    machine = report["machine"]
    print(f"{machine['cpu']}, {machine['cores']} cores, Python {machine['python']}; load "
          f"{machine['load_before'][0]:.2f} before, {machine['load_after'][0]:.2f} after; best "
          f"of {args.repeats} runs of about {args.batch_ms:g} ms each")
    print(f"{'FMU':26s} {'FMI':>4s} {'floor':>6s} {'numerics':>9s} {'cost':>7s} "
          f"{'(cost-num)/floor':>16s} <={LIMIT:g}  {'adapter':>7s} {'FMI path':>8s} "
          f"{'floor at load':>13s} {'literal':>7s} {'cost-loaded':>11s} "
          f"{'1+(cost-loaded)/floor':>21s} <={LIMIT:g}")
    for row in report["rows"]:
        print(f"{row['fmu']:26s} {row['fmi']:>4s} {row['floor_us']:6.1f} {row['numerics_us']:9.1f} "
              f"{row['cost_us']:7.1f} {row['ratio']:16.2f} {'pass' if row['pass'] else 'FAIL'}  "
              f"{row['python_us'] - row['numerics_us']:7.1f} {row['cost_us'] - row['python_us']:8.1f} "
              f"{row['floor_at_load_us']:13.1f} {'yes' if row['literal_feasible'] else 'no':>7s} "
              f"{row['over_loaded_us']:11.1f} {row['ratio_loaded']:21.2f} "
              f"{'pass' if row['pass_loaded'] else 'FAIL'}")
    passed = sum(row["pass"] for row in report["rows"])
    passed_loaded = sum(row["pass_loaded"] for row in report["rows"])
    print(f"{passed} of {len(report['rows'])} builds within {LIMIT:g} floors + numerics; "
          f"{passed_loaded} within the loaded floor + one floor")
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

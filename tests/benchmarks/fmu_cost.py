"""Cost per step of each of our FMUs through FMI, against the pythonfmu floor.

Run with ``python tests/benchmarks/fmu_cost.py [--steps N]`` (not collected by pytest).
For every FMU (FMI 2.0 build): one batched set of every real input (its start value,
the first input varied a little each step, so that nothing is cached), a doStep at the
FMU's sample time ``dT`` (else 1 ms) and one batched get of every real output, through
our binding, as the master does it; the floor is the same on a do-nothing pythonfmu FMU
(``noop_fmu.py``), measured in the same run. Printed per FMU: microseconds per step and
the ratio to the floor (issue 17 asks each FMU's cost to be at most twice the floor plus
its model's own numerics).
"""
from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1]))

from run import build_noop, fmi_floor_us  # noqa: E402

from orchestrator.build.fmu_build import ensure_fmus  # noqa: E402
from orchestrator.core.binding import open_instance  # noqa: E402
from orchestrator.core.fmu_interface import FmuInterface  # noqa: E402


def step_cost_us(path: Path, steps: int) -> float:
    """Microseconds of one set + doStep + get of every real input and output."""
    interface = FmuInterface.read(path)
    ports = interface.ports.values()
    inputs = [p.name for p in ports if p.causality == "input" and p.type == "Real"]
    outputs = [p.name for p in ports if p.causality == "output" and p.type == "Real"]
    sample = next((float(p.start) for p in ports if p.name == "dT"), 1e-3)
    instance = open_instance("measured", interface)
    try:
        instance.instantiate(0.0, None)
        instance.enter_initialization_mode()
        instance.exit_initialization_mode()
        u, y = instance.transfer(inputs), instance.transfer(outputs)
        starts = np.array([float(interface.ports[n].start) for n in inputs])
        start = time.perf_counter()
        for k in range(steps):
            if inputs:
                u.values[:] = starts
                u.values[0] = starts[0] + 1e-6 * math.sin(k)
            instance.set_reals(u)
            instance.do_step(k * sample, sample)
            instance.get_reals(y)
        return (time.perf_counter() - start) / steps * 1e6
    finally:
        instance.close()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        floor = fmi_floor_us(build_noop(Path(folder)), 10 * args.steps)
    print(f"pythonfmu floor (do-nothing FMU, set + doStep + get): {floor:.1f} us")
    print(f"{'FMU':28s} {'us/step':>9s} {'/ floor':>8s}")
    for name, path in ensure_fmus().items():
        cost = step_cost_us(path, args.steps)
        print(f"{name:28s} {cost:9.1f} {cost / floor:8.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Benchmarks of manipulator-cosim: run with ``python tests/benchmarks/run.py [--quick]``.

Not collected by pytest. Every figure is measured in this one run and printed with the
ratio it feeds; ``--json FILE`` also writes them. Sections:

1. **FMI floor and master overhead**: one batched ``fmi2SetReal`` + ``fmi2DoStep`` +
   ``fmi2GetReal`` through fmpy's ctypes functions on a do-nothing pythonfmu FMU
   (``noop_fmu.py``), against our :class:`~orchestrator.core.master.Master` stepping a chain of
   the same FMUs (per FMU and step). Target: ratio <= 1.2.
2. **Co-simulation / monolithic** for every scenario: our master through FMI against the
   same loop over the FMUs' Python objects called directly (``monolithic.py``); the
   results must be identical, the ratio is the cost of FMI.
3. **Real-time factors** (simulated s per wall s of the stepping loop): flexible link at
   1 kHz (target >= 30), 2-RPR at 10 kHz (>= 1), force control at 500 Hz (>= 20).
4. **Ours / ecos** on the same ``.ssp`` and step (ecos's C++ master through ecospy,
   ``step(n)`` in one call, nothing recorded; ours records every output). Target <= 1.1.
5. **Per-step cost split**: the time inside each FMU's calls (set, step, get) and the
   master's own share, per step.
6. **Sweep speed-up** with 1 and 2 Dask workers (target >= 1.7).
7. **Memory of a long run**: ``surface-probe`` for 10^6 steps (10^5 with ``--quick``),
   streaming every 1000th row to CSV; resident memory sampled during the run.
"""
from __future__ import annotations

import argparse
import json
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

from monolithic import MonolithicMaster  # noqa: E402

from orchestrator.build import package_fmus
from orchestrator.core.binding import FmuInstance, Transfer, open_instance  # noqa: E402
from orchestrator.core.fmu_interface import FmuInterface  # noqa: E402
from orchestrator.core.master import Master, step_count  # noqa: E402
from orchestrator.core.system import System  # noqa: E402
from orchestrator.interop.ecos_runner import import_ecospy  # noqa: E402
from orchestrator.interop.limitations import shorten  # noqa: E402
from orchestrator.interop.tools import ToolUnavailable  # noqa: E402
from orchestrator.io.ssp import PARAMETER_SET, write_ssp  # noqa: E402
from orchestrator.scenarios import SCENARIOS, get  # noqa: E402

RTF_TARGETS = {"flexlink-pc": 30.0, "ider-2rpr": 1.0, "force-case1a": 20.0,
               "force-case1a at 2 ms": 20.0}


def build_noop(folder: Path) -> Path:
    command = [sys.executable, "-m", "pythonfmu", "build", "-f", str(HERE / "noop_fmu.py"),
               "-d", str(folder), "--no-external-tool"]
    subprocess.run(command, check=True, capture_output=True)
    return folder / "Noop.fmu"


def fmi_floor_us(path: Path, steps: int) -> float:
    """Microseconds of one batched set + doStep + get through fmpy's ctypes functions."""
    instance = open_instance("noop", FmuInterface.read(path))
    try:
        instance.instantiate(0.0, None)
        instance.enter_initialization_mode()
        instance.exit_initialization_mode()
        u, y = instance.transfer(["u"]), instance.transfer(["y"])
        fmu = instance._fmu
        component, set_real, do_step, get_real = (fmu.component, instance._set_real,
                                                  instance._do_step, instance._get_real)
        h = 1e-3
        start = time.perf_counter()
        for k in range(steps):
            set_real(component, u.vr, 1, u.buffer)
            do_step(component, k * h, h, 1)
            get_real(component, y.vr, 1, y.buffer)
        return (time.perf_counter() - start) / steps * 1e6
    finally:
        instance.close()


def noop_chain(path: Path, steps: int, chain: int = 4) -> System:
    """``chain`` FMUs ``path`` in a row (``y`` to ``u``), ``steps`` steps of 1 ms."""
    system = System("noop-chain", step=1e-3, stop=steps * 1e-3, resolver=package_fmus)
    for i in range(chain):
        system.add(f"n{i}", str(path))
        if i:
            system.connect(f"n{i - 1}.y", f"n{i}.u")
    return system.resolve()


def master_us_per_fmu_step(path: Path, steps: int, chain: int = 4,
                           stepping: str = "python") -> float:
    """Our master's wall time per FMU and step on a chain of ``chain`` FMUs ``path``, with
    the Python or the compiled stepping loop."""
    results = Master(noop_chain(path, steps, chain), stepping=stepping).run()
    return results.info["wall_time_s"] / (steps * chain) * 1e6


def scenario_system(name: str, steps: int) -> System:
    system = get(name).system()
    shorten(system, min(system.stop, steps * system.step))
    return system.resolve()


def cosim_vs_monolithic(steps: int) -> list:
    rows = []
    for name in sorted(SCENARIOS):
        system = scenario_system(name, steps)
        runs = {}
        for label, master in (("cosim", Master), ("monolithic", MonolithicMaster)):
            try:
                runs[label] = master(system).run()
            except Exception as error:  # scenarios that stop by design keep their results
                runs[label] = getattr(error, "results", None)
        cosim, mono = runs["cosim"], runs["monolithic"]
        same = (cosim is not None and mono is not None and cosim.names == mono.names
                and np.array_equal(cosim.data, mono.data))
        rows.append({"scenario": name, "steps": len(cosim.time) - 1,
                     "cosim_s": cosim.info["wall_time_s"],
                     "monolithic_s": mono.info["wall_time_s"],
                     "ratio": cosim.info["wall_time_s"] / mono.info["wall_time_s"],
                     "identical_results": same})
    return rows


def force_loop_at_2ms() -> System:
    """force-case1a with every FMU at the controller's 2 ms (500 Hz), the arm in 4 RK4
    sub-steps (the single-rate coupling docs/performance.md compares with the 0.2 ms default)."""
    system = get("force-case1a").system()
    system.step = 2e-3
    system.components["controller"].step_multiple = 1
    system.components["arm"].parameters["substeps"] = 4
    return system


def realtime_factors(quick: bool) -> list:
    rows = []
    for label, stop in (("flexlink-pc", 2.0), ("ider-2rpr", 0.05 if quick else 0.2),
                        ("force-case1a", 0.2 if quick else 1.0),
                        ("force-case1a at 2 ms", 0.4 if quick else 2.0)):
        system = force_loop_at_2ms() if label.endswith("2 ms") else get(label).system()
        shorten(system, stop)
        results = Master(system.resolve()).run()
        rows.append({"scenario": label, "step_s": system.step, "simulated_s": system.stop,
                     "realtime_factor": results.info["realtime_factor"],
                     "target": RTF_TARGETS[label]})
    return rows


def resident_mb() -> float:
    """This process's resident set size [MB] (Linux /proc)."""
    with open("/proc/self/statm") as handle:
        return int(handle.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def long_run_memory(steps: int) -> dict:
    system = get("surface-probe").system()
    system.stop = steps * system.step
    samples = []

    def sample(done):
        samples.append((done, resident_mb()))
    with tempfile.TemporaryDirectory() as folder:
        master = Master(system.resolve(), every=1000, stream_to=Path(folder) / "r.csv")
        results = master.run(progress=sample)
    tenth = next(mb for done, mb in samples if done >= steps // 10)
    return {"steps": steps, "rows_written": len(results.time),
            "rss_at_10_percent_mb": tenth, "rss_at_end_mb": samples[-1][1],
            "growth_mb": samples[-1][1] - tenth, "wall_time_s": results.info["wall_time_s"]}


def ours_vs_ecos(steps: int, system_of=None, repeats: int = 1) -> list:
    """Our master's wall time over ecos's on the same SSP of ``surface-probe`` and
    ``flexlink-pc``; ``system_of(name, steps)`` makes the resolved system (default
    :func:`scenario_system`); each the best of ``repeats`` runs, alternated."""
    try:
        ecospy = import_ecospy()
    except ToolUnavailable as error:
        return [{"skipped": str(error)}]
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for name in ("surface-probe", "flexlink-pc"):
            system = (system_of or scenario_system)(name, steps)
            path = write_ssp(system, Path(folder) / f"{name}.ssp")
            ecospy.EcosLib.set_log_level("warn")
            times = {"ours": [], "ecos": []}
            for _ in range(repeats):
                times["ours"].append(Master(system).run().info["wall_time_s"])
                times["ecos"].append(ecos_seconds(ecospy, path, system))
            ours, ecos = min(times["ours"]), min(times["ecos"])
            rows.append({"scenario": name, "steps": step_count(system.stop, system.step),
                         "ours_s": ours, "ecos_s": ecos, "ratio": ours / ecos})
    return rows


def ecos_seconds(ecospy, path: Path, system: System) -> float:
    """ecos's wall time stepping the SSP ``path`` to the system's stop, in one call."""
    sim = ecospy.EcosSimulation(ssp_path=str(path), step_size=system.step)
    try:
        sim.init(parameter_set=PARAMETER_SET)
        start = time.perf_counter()
        sim.step(step_count(system.stop, system.step))
        seconds = time.perf_counter() - start
        sim.terminate()
    finally:
        sim.free()
    return seconds


class TimedInstance:
    """Wraps an instance, adding up the wall time of its set, step and get calls."""

    def __init__(self, instance: FmuInstance):
        self.instance = instance
        self.seconds = {"set": 0.0, "step": 0.0, "get": 0.0}

    def __getattr__(self, key):
        return getattr(self.instance, key)

    def _timed(self, key, call, *args):
        start = time.perf_counter()
        result = call(*args)
        self.seconds[key] += time.perf_counter() - start
        return result

    def set_reals(self, transfer: Transfer):
        return self._timed("set", self.instance.set_reals, transfer)

    def do_step(self, t, h):
        return self._timed("step", self.instance.do_step, t, h)

    def get_reals(self, transfer: Transfer):
        return self._timed("get", self.instance.get_reals, transfer)


class TimedMaster(Master):
    def open_instance(self, name):
        timed = TimedInstance(super().open_instance(name))
        self.timed[name] = timed
        return timed


def cost_split(name: str, steps: int) -> dict:
    system = scenario_system(name, steps)
    master = TimedMaster(system)
    master.timed = {}
    results = master.run()
    n = len(results.time) - 1
    per_step = {c: {k: v / n * 1e6 for k, v in t.seconds.items()}
                for c, t in master.timed.items()}
    inside = sum(sum(v.values()) for v in per_step.values())
    total = results.info["wall_time_s"] / n * 1e6
    return {"scenario": name, "us_per_step": total, "inside_fmu_calls_us": per_step,
            "master_us": total - inside}


def sweep_speedup() -> dict:
    try:
        import sweep_speedup as module
    except ImportError as error:
        return {"skipped": f"not available: {error}"}
    try:
        return module.measure()
    except ImportError as error:
        return {"skipped": f"Dask not installed: {error}"}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps (a smoke run)")
    parser.add_argument("--json", help="also write the figures to this file")
    args = parser.parse_args(argv)
    steps = 300 if args.quick else 2000
    figures = {"machine": {"platform": platform.platform(), "python": platform.python_version(),
                           "cpus": os.cpu_count(), "processor": platform.processor()}}
    with tempfile.TemporaryDirectory() as folder:
        noop = build_noop(Path(folder))
        # Alternated and repeated, the best of each: robust to other load on the machine.
        floors, masters = [], []
        for _ in range(3):
            floors.append(fmi_floor_us(noop, 10 * steps))
            masters.append(master_us_per_fmu_step(noop, 5 * steps))
        floor, master = min(floors), min(masters)
    figures["fmi_floor"] = {"floor_us": floor, "master_us_per_fmu_step": master,
                            "ratio": master / floor, "target": 1.2}
    print(f"1. FMI floor (set + doStep + get, do-nothing FMU): {floor:.2f} us; master per FMU "
          f"and step: {master:.2f} us; ratio {master / floor:.2f} (target <= 1.2)")
    figures["cosim_vs_monolithic"] = cosim_vs_monolithic(steps)
    print("2. co-simulation / monolithic (same loop, FMU objects called directly):")
    for row in figures["cosim_vs_monolithic"]:
        print(f"   {row['scenario']:<20} {row['steps']:>6} steps  cosim {row['cosim_s']:.3f} s  "
              f"monolithic {row['monolithic_s']:.3f} s  ratio {row['ratio']:.2f}  "
              f"identical results: {row['identical_results']}")
    figures["realtime_factors"] = realtime_factors(args.quick)
    print("3. real-time factors:")
    for row in figures["realtime_factors"]:
        print(f"   {row['scenario']:<14} step {row['step_s']:g} s: {row['realtime_factor']:.2f} "
              f"(target >= {row['target']:g})")
    figures["ours_vs_ecos"] = ours_vs_ecos(steps)
    print("4. ours / ecos (same .ssp and step):")
    for row in figures["ours_vs_ecos"]:
        print("   " + (row["skipped"] if "skipped" in row else
                       f"{row['scenario']:<14} ours {row['ours_s']:.3f} s  ecos "
                       f"{row['ecos_s']:.3f} s  ratio {row['ratio']:.2f} (target <= 1.1)"))
    figures["cost_split"] = [cost_split(n, steps) for n in ("surface-probe", "flexlink-pc",
                                                            "ider-2rpr", "force-case1a")]
    print("5. per-step cost split (us per step: inside each FMU's set/step/get, master):")
    for row in figures["cost_split"]:
        inside = ", ".join(f"{c} {sum(v.values()):.1f} (set {v['set']:.1f}, step "
                           f"{v['step']:.1f}, get {v['get']:.1f})"
                           for c, v in row["inside_fmu_calls_us"].items())
        print(f"   {row['scenario']:<14} total {row['us_per_step']:.1f}: {inside}; master "
              f"{row['master_us']:.1f}")
    figures["sweep_speedup"] = sweep_speedup()
    print(f"6. sweep speed-up, 2 vs 1 Dask workers: {figures['sweep_speedup']}")
    figures["long_run_memory"] = long_run_memory(10**5 if args.quick else 10**6)
    memory = figures["long_run_memory"]
    print(f"7. {memory['steps']} steps of surface-probe streaming every 1000th row: resident "
          f"{memory['rss_at_10_percent_mb']:.1f} MB at 10 %, {memory['rss_at_end_mb']:.1f} MB "
          f"at the end (growth {memory['growth_mb']:+.1f} MB), {memory['wall_time_s']:.0f} s")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())

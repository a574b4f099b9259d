"""Native against pythonfmu builds (issue 17): ``python tests/benchmarks/native.py [--quick]``.

Not collected by pytest. Every figure is measured in this one run, for both builds, and
printed with the ratio or factor it feeds; ``--json FILE`` also writes them.

1. **FMI floor**: one batched set + doStep + get through fmpy's ctypes functions on a
   do-nothing FMU: the pythonfmu ``Noop`` (``noop_fmu.py``) and its native build with the
   runtime of ``fmus/native`` (``noop_native.c``); and our master stepping a chain of four
   of them, per FMU and step, with the Python loop (its overhead above the floor) and the
   compiled one (which makes the calls from C: no ctypes, so below that floor).
2. **Real-time factors** (simulated s per wall s of the stepping loop: compiled where it
   applies, and the native builds also with the Python loop) of ``flexlink-pc``
   (1 kHz, target >= 100), ``ider-2rpr`` (10 kHz, first-order hold, >= 10) and
   ``force-case1a`` (contact at 5 kHz, >= 20), with ``--build python`` and ``native``
   (a type without a native model runs its pythonfmu build; the table says which).
3. **Ours / ecos** on the same native ``.ssp`` (ecos's C++ master through ecospy,
   ``step(n)`` in one call; ours records every output). Target <= 1.1.
4. **Sweep**: ``flexlink-pc`` over 64 points on 2 Dask workers, native against Python,
   the wall-time ratio.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1]))

from run import build_noop, fmi_floor_us, master_us_per_fmu_step, ours_vs_ecos  # noqa: E402

from orchestrator.build import BUILDS, NativeFmus  # noqa: E402
from orchestrator.build.native_build import build_native, runtime_sources  # noqa: E402
from orchestrator.core.master import Master  # noqa: E402
from orchestrator.interop.limitations import shorten  # noqa: E402
from orchestrator.runs.sweep import sweep  # noqa: E402
from orchestrator.scenarios import get  # noqa: E402
from orchestrator.scenarios.parameters import scenario_system  # noqa: E402

#: scenario -> (target real-time factor, simulated seconds measured, with --quick)
RTF = {"flexlink-pc": (100.0, 5.0, 1.0), "ider-2rpr": (10.0, 1.0, 0.05),
       "force-case1a": (20.0, 1.0, 0.2)}
#: Runs of each real-time factor and of ours / ecos; the best is kept (robust to other
#: load on a shared machine, as the floors are).
REPEATS = 3
SWEEP_GRID = {"Kp": [22.0, 24.0, 26.0, 28.0, 30.0, 32.0, 34.0, 36.0],
              "Kd": [5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0]}


def noop_native(noop: Path, folder: Path) -> Path:
    """The native build of ``Noop`` with the do-nothing model ``noop_native.c``."""
    return build_native("Noop", folder / "native", noop,
                        files=runtime_sources(2) + [HERE / "noop_native.c"])


def floors(steps: int) -> dict:
    """The floor and the master's cost per FMU and step, both builds (best of three,
    alternated: robust to other load on the machine)."""
    rows = {}
    with tempfile.TemporaryDirectory() as folder:
        python = build_noop(Path(folder))
        paths = {"python": python, "native": noop_native(python, Path(folder))}
        for build, path in paths.items():
            floor = min(fmi_floor_us(path, 10 * steps) for _ in range(3))
            master = min(master_us_per_fmu_step(path, 5 * steps) for _ in range(3))
            compiled = min(master_us_per_fmu_step(path, 5 * steps, stepping="compiled")
                           for _ in range(3))
            rows[build] = {"floor_us": floor, "master_us_per_fmu_step": master,
                           "master_overhead_us": master - floor,
                           "compiled_us_per_fmu_step": compiled}
    return rows


def realtime_factor(name: str, build: str, stop: float, stepping: str = "auto",
                    repeats: int = REPEATS) -> dict:
    """The best of ``repeats`` runs (the python build: one, it is slow) of ``stop`` s."""
    system = scenario_system(get(name), {}, build=build)
    shorten(system, stop)
    runs = [Master(system, stepping=stepping).run()
            for _ in range(repeats if build == "native" else 1)]
    results = max(runs, key=lambda r: r.info["realtime_factor"])
    native = sorted(n for n, b in getattr(system.resolver, "resolved", {}).items()
                    if b == "native") if isinstance(system.resolver, NativeFmus) else []
    return {"scenario": name, "build": build, "stepping": results.info["stepping"],
            "step_s": system.step, "simulated_s": system.stop,
            "realtime_factor": results.info["realtime_factor"], "native_types": native}


def native_system(name: str, steps: int):
    """The resolved system of scenario ``name`` with the native builds, shortened to at
    most ``steps`` base steps."""
    system = scenario_system(get(name), {}, build="native")
    shorten(system, min(system.stop, steps * system.step))
    return system


def sweep_ratio(stop: float) -> dict:
    times = {}
    with tempfile.TemporaryDirectory(prefix="mcosim-native-sweep-") as folder:
        for build in BUILDS:
            start = time.perf_counter()
            rows = sweep("flexlink-pc", SWEEP_GRID, Path(folder) / build, workers=2,
                         progress=False, stop=stop, build=build)
            times[build] = time.perf_counter() - start
            failed = [row for row in rows if row["status"] != "ok"]
            if failed:
                raise RuntimeError(f"benchmark runs failed ({build}): {failed[:2]}")
    return {"runs": len(SWEEP_GRID["Kp"]) * len(SWEEP_GRID["Kd"]), "stop_s": stop,
            "python_s": times["python"], "native_s": times["native"],
            "ratio": times["python"] / times["native"]}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps (a smoke run)")
    parser.add_argument("--json", help="also write the figures to this file")
    args = parser.parse_args(argv)
    steps = 300 if args.quick else 2000
    figures = {"machine": {"platform": platform.platform(), "python": platform.python_version(),
                           "cpus": os.cpu_count(), "processor": platform.processor()}}
    figures["floors"] = floors(steps)
    print("1. FMI floor (set + doStep + get, do-nothing FMU) and our master per FMU and step:")
    for build, row in figures["floors"].items():
        print(f"   {build:<7} floor {row['floor_us']:.2f} us, master {row['master_us_per_fmu_step']:.2f}"
              f" us: overhead {row['master_overhead_us']:.2f} us, ratio "
              f"{row['master_us_per_fmu_step'] / row['floor_us']:.2f}; compiled loop "
              f"{row['compiled_us_per_fmu_step']:.2f} us per FMU and step")
    runs = [(build, "auto") for build in BUILDS] + [("native", "python")]
    figures["realtime_factors"] = [
        realtime_factor(name, build, quick if args.quick else stop, stepping)
        for name, (_, stop, quick) in RTF.items() for build, stepping in runs]
    print("2. real-time factors:")
    for row in figures["realtime_factors"]:
        target = RTF[row["scenario"]][0]
        print(f"   {row['scenario']:<13} {row['build']:<7} {row['stepping']:<8} loop, step "
              f"{row['step_s']:g} s: "
              f"{row['realtime_factor']:8.2f} (target >= {target:g})"
              + (f"  native: {', '.join(row['native_types'])}" if row["build"] == "native"
                 else ""))
    figures["ours_vs_ecos"] = ours_vs_ecos(10 * steps, native_system, repeats=REPEATS)
    print("3. ours / ecos on the native .ssp:")
    for row in figures["ours_vs_ecos"]:
        print("   " + (row["skipped"] if "skipped" in row else
                       f"{row['scenario']:<14} ours {row['ours_s']:.3f} s  ecos "
                       f"{row['ecos_s']:.3f} s  ratio {row['ratio']:.2f} (target <= 1.1)"))
    figures["sweep"] = sweep_ratio(2.0 if args.quick else 20.0)
    sweep_row = figures["sweep"]
    print(f"4. sweep of {sweep_row['runs']} flexlink-pc runs ({sweep_row['stop_s']:g} s each) on "
          f"2 workers: python {sweep_row['python_s']:.1f} s, native {sweep_row['native_s']:.1f} s, "
          f"ratio {sweep_row['ratio']:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())

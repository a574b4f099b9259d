"""The pythonfmu adapters' cost in instructions, not seconds:
``python tests/benchmarks/fmu_instructions.py [--fmu NAME ...] [--fmi 2 3] [--steps N]
[--cache] [--json FILE] [--dumps]``.

:mod:`fmu_cost` times each FMU's step, its model's numerics and the do-nothing FMU's
floor, and finds the times are not additive: a do-nothing FMU whose step runs a model's
numerics costs more than the floor plus those numerics. This benchmark counts the
instructions of the same loops under ``valgrind --tool=callgrind`` (the runners of
:mod:`fmu_cost`: :class:`~fmu_cost.FmiSteps`, :class:`~fmu_cost.PythonSteps`,
:class:`~fmu_cost.NumericsSteps` and the loaded do-nothing FMU, in one process, one run
each over the same steps of the model), where work is additive, and with ``--cache``
also callgrind's cache simulation (first-level and last-level misses), which shows where
the time of the difference goes.

Per FMU and FMI version, per step: the floor, the numerics, the cost, ``(cost -
numerics) / floor`` (the criterion of issue 17 in instructions: the work the adapter and
the FMI path add to the model's, in floors), the adapter's Python (``python -
numerics``), the FMI path (``cost - python``) and the loaded do-nothing FMU minus the
numerics (in instructions about the floor: the extra time of the loaded FMU is not extra
work).

Each segment is bracketed by callgrind client requests (``CALLGRIND_ZERO_STATS`` and
``CALLGRIND_DUMP_STATS_AT``, from a small C library compiled here, called through
ctypes); its per-step figure is the segment of ``N`` steps minus the brackets alone,
divided by ``N`` (the runner's prologue, two clock reads, is left in: a few instructions
a step). Each segment starts from a full garbage collection, so that the collections the
steps' allocations trigger fall at the same points in every run (else one of the whole
heap, millions of instructions, lands in some segment or other). A fixed hash seed and no
address-space randomisation make two runs agree to a few instructions a step. Needs
valgrind with its headers (Debian: ``valgrind``) and a C compiler; about 4 minutes for
every FMU and both FMI versions.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: The client requests, compiled into a library the measured process loads with ctypes.
MARKS_C = """#include <valgrind/callgrind.h>
void mcosim_zero(void) { CALLGRIND_ZERO_STATS; }
void mcosim_dump(const char *label) { CALLGRIND_DUMP_STATS_AT(label); }
"""
#: Steps of each runner before its segments are counted (first-step work, caches).
WARM_UP = 20


def measure_in_child(marks: Path, names, versions, steps: int, folder: Path) -> None:
    """Run the segments (in the process valgrind runs): for every FMI version the floor,
    then for every FMU its numerics, the adapter's Python, its cost and the loaded
    do-nothing FMU in each version, each warmed up, then counted over ``steps`` steps,
    every runner over the same steps of its model."""
    import ctypes
    import gc

    sys.path.insert(0, str(HERE))
    sys.path.insert(0, str(HERE.parents[1]))
    import fmu_cost
    from orchestrator.build.fmu_build import ensure_fmus

    library = ctypes.CDLL(str(marks))
    library.mcosim_dump.argtypes = [ctypes.c_char_p]

    def segments(label: str, runner) -> None:
        gc.collect()
        for count in ("skip", 0):  # a dump after uncounted work may hold some of it
            library.mcosim_zero()
            library.mcosim_dump(f"{label}|{count}".encode())  # the brackets alone
        runner.steps = steps
        gc.collect()
        library.mcosim_zero()
        runner.run()
        library.mcosim_dump(f"{label}|{steps}".encode())

    paths = {v: ensure_fmus(names, fmi_version=v) for v in versions}
    noop = {2: fmu_cost.build_noop, 3: fmu_cost.build_noop3}
    loaded, work = {}, {}
    for version in versions:
        floor = fmu_cost.FmiSteps(noop[version](folder / f"fmi{version}"), "Noop")
        floor.run()
        segments(f"floor|-|{version}", floor)
        floor.close()
        module, text = fmu_cost.LOADED_NOOP[version]
        loaded[version] = fmu_cost.FmiSteps(
            fmu_cost.build_script(folder / module, module, text, version), "Noop")
        work[version] = sys.modules[module]
    for name in names:
        runners = [("numerics", "-", fmu_cost.NumericsSteps(name)),
                   ("python", "-", fmu_cost.PythonSteps(name))]
        for version in versions:
            work[version].WORK = fmu_cost.NumericsSteps(name).next
            runners += [("cost", version, fmu_cost.FmiSteps(paths[version][name], name)),
                        ("loaded", version, loaded[version])]
        for _, _, runner in runners:
            runner.steps = WARM_UP
            runner.run()
        for kind, version, runner in runners:
            segments(f"{kind}|{name}|{version}", runner)
        for kind, _, runner in runners:
            if kind == "cost":
                runner.close()
    for runner in loaded.values():
        runner.close()


def read_dumps(out: Path) -> dict:
    """The events of every client-request dump of ``out`` (``out.1``, ``out.2``, ...), by
    label: ``{label: {event: count}}``."""
    dumps = {}
    for path in out.parent.glob(out.name + ".*"):
        text = path.read_text(errors="replace")
        label = re.search(r"^desc: Trigger: Client Request: (.*)$", text, re.M)
        events = re.search(r"^events: (.*)$", text, re.M).group(1).split()
        summary = [int(n) for n in re.search(r"^summary: (.*)$", text, re.M).group(1).split()]
        if label:  # callgrind leaves trailing zero counts out
            dumps[label.group(1)] = dict(zip(events, summary + [0] * len(events)))
    return dumps


def per_step(dumps: dict, kind: str, name: str, version, steps: int) -> dict:
    """Events per step of one runner: its segment of ``steps`` steps minus the brackets
    alone, over ``steps``."""
    full, empty = dumps[f"{kind}|{name}|{version}|{steps}"], dumps[f"{kind}|{name}|{version}|0"]
    return {event: (full[event] - empty[event]) / steps for event in full}


def report(dumps: dict, names, versions, steps: int) -> list:
    rows = []
    for name in names:
        numerics = per_step(dumps, "numerics", name, "-", steps)
        python = per_step(dumps, "python", name, "-", steps)
        for version in versions:
            floor = per_step(dumps, "floor", "-", version, steps)
            cost = per_step(dumps, "cost", name, version, steps)
            loaded = per_step(dumps, "loaded", name, version, steps)
            row = {"fmu": name, "fmi": f"{version}.0"}
            for event in floor:
                row[event] = {"floor": floor[event], "numerics": numerics[event],
                              "python": python[event], "cost": cost[event],
                              "loaded": loaded[event]}
            rows.append(row)
    return rows


def main(argv=None) -> int:
    sys.path.insert(0, str(HERE.parents[1]))
    import fmus

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", nargs="+", choices=list(fmus.FMU_SCRIPTS),
                        help="only these FMUs (default: all)")
    parser.add_argument("--fmi", type=int, nargs="+", default=[2, 3], choices=(2, 3))
    parser.add_argument("--steps", type=int, default=100, help="steps of a counted segment")
    parser.add_argument("--cache", action="store_true",
                        help="also simulate the caches (misses; about twice as slow)")
    parser.add_argument("--json", type=Path, help="also write the figures to this file")
    parser.add_argument("--dumps", action="store_true",
                        help="also print every segment's counts as callgrind dumped them")
    parser.add_argument("--child", nargs=2, metavar=("MARKS", "FOLDER"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    names = list(fmus.FMU_SCRIPTS) if args.fmu is None else args.fmu
    if args.child:
        measure_in_child(Path(args.child[0]), names, args.fmi, args.steps, Path(args.child[1]))
        return 0
    missing = [tool for tool in ("valgrind", "setarch", "cc") if shutil.which(tool) is None]
    if missing:
        print(f"needs {', '.join(missing)} (Debian: apt-get install valgrind gcc)",
              file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory(prefix="mcosim-fmu-instructions-") as temp:
        folder = Path(temp)
        marks = folder / "libmarks.so"
        (folder / "marks.c").write_text(MARKS_C)
        compiled = subprocess.run(["cc", "-O1", "-shared", "-fPIC", "-o", str(marks),
                                   str(folder / "marks.c")], capture_output=True, text=True)
        if compiled.returncode:
            print(f"cannot compile the client requests (valgrind's headers?):\n"
                  f"{compiled.stderr}", file=sys.stderr)
            return 1
        out = folder / "callgrind.out"
        command = ["setarch", "-R", "valgrind", "--tool=callgrind",
                   f"--callgrind-out-file={out}", f"--cache-sim={'yes' if args.cache else 'no'}",
                   sys.executable, str(Path(__file__).resolve()), "--child", str(marks),
                   str(folder), "--fmi", *map(str, args.fmi), "--steps", str(args.steps),
                   "--fmu", *names]
        done = subprocess.run(command, capture_output=True, text=True,
                              env=dict(os.environ, PYTHONHASHSEED="0"))
        if done.returncode:
            print(done.stderr[-4000:], file=sys.stderr)
            return 1
        dumps = read_dumps(out)
        if args.dumps:
            for label, events in sorted(dumps.items()):
                print(label, events)
        rows = report(dumps, names, args.fmi, args.steps)
    print(f"instructions per step (callgrind), {args.steps} steps after {WARM_UP}; "
          f"ratio = (cost - numerics) / floor")
    print(f"{'FMU':26s} {'FMI':>4s} {'floor':>8s} {'numerics':>10s} {'cost':>10s} "
          f"{'ratio':>6s} {'adapter':>8s} {'FMI path':>8s} {'loaded-num':>10s}"
          + ("  misses (I1+D1, LL): floor, loaded-num, cost-num" if args.cache else ""))
    for row in rows:
        ir = row["Ir"]
        line = (f"{row['fmu']:26s} {row['fmi']:>4s} {ir['floor']:8.0f} {ir['numerics']:10.0f} "
                f"{ir['cost']:10.0f} {(ir['cost'] - ir['numerics']) / ir['floor']:6.2f} "
                f"{ir['python'] - ir['numerics']:8.0f} {ir['cost'] - ir['python']:8.0f} "
                f"{ir['loaded'] - ir['numerics']:10.0f}")
        if args.cache:
            first = {k: row["I1mr"][k] + row["D1mr"][k] + row["D1mw"][k] for k in ir}
            last = {k: row["ILmr"][k] + row["DLmr"][k] + row["DLmw"][k] for k in ir}
            line += "  " + ", ".join(
                f"{m['floor']:.0f}/{m['loaded'] - m['numerics']:.0f}/{m['cost'] - m['numerics']:.0f}"
                for m in (first, last))
        print(line)
    if args.json:
        args.json.write_text(json.dumps({"steps": args.steps, "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

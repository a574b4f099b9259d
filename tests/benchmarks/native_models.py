"""The native models' own cost (issue 17): ``python tests/benchmarks/native_models.py``.

Not collected by pytest. Runs ``ider-2rpr``, ``force-case1a`` and ``flexlink-pc`` (short)
with the native builds through our master and records every FMI call each FMU gets
(parameters, sets, gets, steps, with their values); then replays each FMU's calls on its
native library from C (``native_replay.c``), with no Python and no ctypes in the loop,
and prints per FMU the microseconds of one doStep, one GetReal and one SetReal (the
fastest of ``--repetitions`` replays), and what they add up to per base step against the
wall time per base step the scenario's real-time-factor target leaves for every FMU and
the master together. Every figure is measured in this one run. ``--values DIR`` also
writes every value each replay got (``<scenario>.<component>.bin``, doubles), to compare
two builds of the models bit for bit (``cmp``).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))

import fmpy  # noqa: E402

from orchestrator.build.host_loader import compiler  # noqa: E402
from orchestrator.core import binding  # noqa: E402
from orchestrator.core.master import Master  # noqa: E402
from orchestrator.interop.limitations import shorten  # noqa: E402
from orchestrator.scenarios import get  # noqa: E402
from orchestrator.scenarios.parameters import scenario_system  # noqa: E402

#: scenario -> (target real-time factor, simulated seconds recorded)
SCENARIOS = {"ider-2rpr": (10.0, 0.05), "force-case1a": (20.0, 0.2), "flexlink-pc": (100.0, 1.0)}


class Recorder:
    """Records the FMI 2.0 calls of every instance the binding makes (native_replay.c's
    trace lines), by wrapping the instance's ctypes functions and fmpy methods."""

    def __init__(self):
        self.traces = {}  # component -> (FMU path, model identifier, lines)
        self._instantiate = binding.Fmi2Instance.instantiate

    def __enter__(self):
        recorder = self

        def instantiate(instance, start_time, stop_time):
            recorder._instantiate(instance, start_time, stop_time)
            recorder._wrap(instance, start_time)
        binding.Fmi2Instance.instantiate = instantiate
        return self

    def __exit__(self, *exception):
        binding.Fmi2Instance.instantiate = self._instantiate

    def _wrap(self, instance, start_time):
        lines = [f"I {start_time!r}"]
        self.traces[instance.name] = (Path(instance.interface.path),
                                      instance.interface.model_identifier, lines)
        fmu = instance._fmu
        for method, tag in (("setReal", "R"), ("setInteger", "N"), ("setBoolean", "B"),
                            ("setString", "S")):
            setattr(fmu, method, self._setter(getattr(fmu, method), tag, lines))
        for method, tag in (("enterInitializationMode", "E"), ("exitInitializationMode", "X")):
            original = getattr(fmu, method)
            setattr(fmu, method, lambda *a, _o=original, _t=tag: (lines.append(_t), _o(*a))[1])
        set_real, get_real, do_step = instance._set_real, instance._get_real, instance._do_step

        def set_reals(component, vr, n, values):
            lines.append(f"R {n} " + " ".join(f"{vr[i]} {values[i]!r}" for i in range(n)))
            return set_real(component, vr, n, values)

        def get_reals(component, vr, n, values):
            lines.append(f"G {n} " + " ".join(str(vr[i]) for i in range(n)))
            return get_real(component, vr, n, values)

        def step(component, t, h, no_rollback, *tail):
            lines.append(f"D {t!r} {h!r}")
            return do_step(component, t, h, no_rollback, *tail)
        instance._set_real, instance._get_real, instance._do_step = set_reals, get_reals, step

    @staticmethod
    def _setter(original, tag, lines):
        def setter(vr, values):
            if tag == "S":
                texts = (v if isinstance(v, str) else v.decode() for v in values)
                lines.append(f"S {len(vr)} " + " ".join(f"{r} {t}" for r, t in zip(vr, texts)))
            else:
                lines.append(f"{tag} {len(vr)} " + " ".join(f"{r} {float(v)!r}"
                                                            for r, v in zip(vr, values)))
            return original(vr, values)
        return setter


def record(name: str, stop: float):
    """The traces of scenario ``name`` run for ``stop`` s with the native builds, and its
    number of base steps."""
    system = scenario_system(get(name), {}, build="native")
    shorten(system, stop)
    with Recorder() as recorder:
        Master(system).run()
    return recorder.traces, round(stop / system.step), system.step


def replay_program(folder: Path) -> Path:
    program = folder / "native_replay"
    headers = Path(fmpy.__file__).parent / "c-code"
    subprocess.run([str(compiler()), "-O2", "-std=c99", "-Wall", "-Wextra", f"-I{headers}",
                    "-o", str(program), str(HERE / "native_replay.c"), "-ldl"], check=True)
    return program


def replay(program: Path, folder: Path, fmu: Path, identifier: str, lines, repetitions: int,
           values: Path = None) -> dict:
    """The fastest replay's microseconds per call, and the calls per replay."""
    library = folder / f"{identifier}.so"
    if not library.exists():
        with zipfile.ZipFile(fmu) as archive:
            library.write_bytes(archive.read(f"binaries/linux64/{identifier}.so"))
    trace = folder / f"{identifier}-{len(lines)}.trace"
    trace.write_text("\n".join(lines) + "\n")
    command = [str(program), str(library), str(trace), str(repetitions)]
    output = subprocess.run(command + ([str(values)] if values else []), check=True,
                            capture_output=True, text=True).stdout.split()
    step_us, steps, get_us, gets, set_us, sets = (float(x) for x in output)
    return {"do_step_us": step_us, "get_reals_us": get_us, "set_reals_us": set_us,
            "do_steps": int(steps), "gets": int(gets), "sets": int(sets)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=30, help="replays per FMU")
    parser.add_argument("--values", type=Path, help="write the values got into this folder")
    parser.add_argument("--json", help="also write the figures to this file")
    args = parser.parse_args(argv)
    if args.values:
        args.values.mkdir(parents=True, exist_ok=True)
    figures = {}
    with tempfile.TemporaryDirectory(prefix="mcosim-native-models-") as temp:
        folder = Path(temp)
        program = replay_program(folder)
        for name, (target, stop) in SCENARIOS.items():
            traces, steps, step = record(name, stop)
            budget = 1e6 * step / target
            rows = {}
            print(f"{name}: {steps} base steps of {step * 1e6:g} us; real-time factor "
                  f"{target:g} leaves {budget:.1f} us per base step for every FMU and the "
                  f"master")
            print(f"   {'component':<12} {'FMU':<26} {'doStep':>8} {'GetReal':>8} "
                  f"{'SetReal':>8}   per base step")
            for component, (fmu, identifier, lines) in traces.items():
                values = args.values / f"{name}.{component}.bin" if args.values else None
                row = replay(program, folder, fmu, identifier, lines, args.repetitions, values)
                row["per_base_step_us"] = (row["do_step_us"] * row["do_steps"]
                                           + row["get_reals_us"] * row["gets"]
                                           + row["set_reals_us"] * row["sets"]) / steps
                rows[component] = {"fmu": identifier, **row}
                print(f"   {component:<12} {identifier:<26} {row['do_step_us']:8.2f} "
                      f"{row['get_reals_us']:8.2f} {row['set_reals_us']:8.2f}   "
                      f"{row['per_base_step_us']:.2f} us")
            total = sum(row["per_base_step_us"] for row in rows.values())
            print(f"   every FMU: {total:.2f} us per base step, {100 * total / budget:.0f} % of "
                  f"the {budget:.1f} us")
            figures[name] = {"target_realtime_factor": target, "budget_us": budget,
                             "total_us": total, "components": rows}
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

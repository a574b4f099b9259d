"""The ``mcosim`` commands: each reads its parsed arguments, calls the library, prints.

Exit codes: 0 success, :data:`EXIT_FAILED_RUN` for a run (or a check) that failed,
:data:`EXIT_BAD_INPUT` for input that cannot be used (reported by :func:`orchestrator.cli.main`).
"""
from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

from ..build import BUILDS, fmus_of_build, package_fmus
from ..core.errors import ConfigurationError, Interrupted, SimulationError
from ..scenarios.parameters import (
    apply_overrides,
    apply_run_settings,
    design_value,
    parse_assignment,
    scenario_system,
)

EXIT_FAILED_RUN = 1
EXIT_BAD_INPUT = 2


def _assignments(args) -> list:
    return [parse_assignment(a) for a in getattr(args, "set", None) or []]


def _apply_replacements(system, args) -> None:
    from ..io.swap import apply_replacements
    apply_replacements(system, getattr(args, "replace", None) or [],
                       getattr(args, "swap", None) or [])


def _apply_run_settings(system, args) -> None:
    apply_run_settings(system, getattr(args, "step", None), getattr(args, "stop", None),
                       getattr(args, "algorithm", None))


def _scenario_system(name: str, args=None):
    from ..scenarios import get
    scenario = get(name)
    if args is None:
        return scenario, scenario.system()
    system = scenario_system(scenario, dict(_assignments(args)),
                             int(getattr(args, "fmi_version", None) or 2),
                             lambda s: _apply_replacements(s, args),
                             getattr(args, "build", None) or BUILDS[0])
    _apply_run_settings(system, args)
    return scenario, system


def cmd_build(args) -> int:
    from ..build.fmu_build import default_fmu_dir, ensure_fmus
    version = int(args.fmi_version)
    out = Path(args.out) if args.out else default_fmu_dir(version)
    ensure_fmus(out=out, force=args.force, fmi_version=version,
                report=lambda name, built: print(f"{'built  ' if built else 'current'} "
                                                  f"{out / (name + '.fmu')}"))
    if args.native:
        from ..build.fmu_build import identifiers
        from ..build.native_build import NATIVE, ensure_native
        native = out / "native"
        ensure_native(out=native, force=args.force, python_dir=out, fmi_version=version,
                      report=lambda name, built: print(f"{'built  ' if built else 'current'} "
                                                        f"{native / (name + '.fmu')}"))
        missing = [name for name in identifiers() if name not in NATIVE]
        if missing:
            print(f"no native model: {', '.join(missing)}")
    return 0


def cmd_validate(args) -> int:
    """``mcosim validate``: our builds (built first), or with ``--dir`` every ``.fmu`` of a
    folder, ours or anyone's (see :mod:`orchestrator.build.validation`).

    Each FMU gets a line ``STATUS PATH  (identifier, FMI version, ours or third-party:
    generationTool)`` and its findings indented under it; exit 1 when an FMU cannot run
    in our master or an FMU of ours has any finding, else 0.
    """
    from ..build.fmu_build import FMI_VERSIONS, default_fmu_dir, ensure_fmus
    from ..build.validation import check, fmi_version_of, fmutool_available
    if args.dir:
        folders = [Path(args.dir)]
        if not folders[0].is_dir():
            raise ConfigurationError(f"validate --dir: {folders[0]} is not a folder")
    else:
        versions = [int(args.fmi_version)] if args.fmi_version else FMI_VERSIONS
        folders = []
        for version in versions:
            folders.append(default_fmu_dir(version))
            ensure_fmus(out=folders[-1], fmi_version=version)
    files = [path for folder in folders for path in sorted(folder.glob("*.fmu"))]
    if args.dir and args.fmi_version:  # an unreadable FMU stays, to be reported
        files = [p for p in files if fmi_version_of(p) in ("", f"{args.fmi_version}.0")]
    if not files:
        version = f"FMI {args.fmi_version}.0 " if args.dir and args.fmi_version else ""
        print(f"no {version}FMU in {', '.join(str(f) for f in folders)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    reports = []
    for path in files:
        report = check(path)
        reports.append(report)
        about = f"  ({report.about()})" if report.about() else ""
        print(f"{report.status():<10} {path}{about}")
        for line in report.lines():
            print(f"    {line}")
    problems = sum(len(r.problems()) for r in reports)
    ours = sum(r.ours for r in reports)
    conventions = ("conventions" if ours == len(reports) else
                   f"conventions on the {ours} of ours" if ours else "no FMU of ours")
    checks = f"fmpy, {conventions}" + (", fmutool -check" if fmutool_available() else
                                       ", fmutool not installed")
    summary = f"{_count(len(reports), 'FMU')} checked ({checks}): {_count(problems, 'problem')}"
    blocked = [r.path.name for r in reports if not r.runnable]
    if blocked:
        summary += f"; {len(blocked)} cannot run in our master ({', '.join(blocked)})"
    other = sum(len(r.findings()) - len(r.problems()) for r in reports)
    if other:
        summary += (f"; {_count(other, 'finding')} on third-party FMUs that do not stop "
                    f"them running (not counted)")
    print(summary)
    return 0 if problems == 0 else EXIT_FAILED_RUN


def _count(number: int, noun: str) -> str:
    return f"{number} {noun}{'' if number == 1 else 's'}"


def cmd_fmus(args) -> int:
    from ..build.fmu_build import ensure_fmus
    from ..build.fmu_reference import fmu_tables, reference_page
    paths = ensure_fmus()
    if args.write:
        target = Path(args.write)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(reference_page(paths))
        print(f"wrote {Path(target).absolute()}")
    else:
        print(fmu_tables(paths))
    return 0


def cmd_list(args) -> int:
    from ..scenarios import SCENARIOS
    width = max(len(n) for n in SCENARIOS)
    for name, scenario in SCENARIOS.items():
        print(f"{name:<{width}}  {scenario.description}")
    return 0


def cmd_show(args) -> int:
    from ..scenarios.describe import describe
    if args.scenario.endswith(".ssp"):
        from ..io.ssp import open_ssp
        with open_ssp(args.scenario, resolver=package_fmus) as system:
            print(describe(system.resolve()))
        return 0
    scenario, system = _scenario_system(args.scenario, args)
    print(describe(system, scenario))
    return 0


def _run(system, out, scenario, args) -> int:
    from ..runs.run import execute
    quiet = args.quiet
    for note in system.notes:  # how the system was read (e.g. an SSP without a step)
        print(f"note: {note}", file=sys.stderr)
    try:
        summary = execute(system, out, scenario.summarize if scenario else None,
                          scenario.plot if scenario else None, progress=not quiet,
                          record_every=args.record_every, energy_audit=args.energy_audit,
                          coupling_pc=args.coupling_pc,
                          isolate=() if args.isolate is None else (args.isolate or True))
    except Interrupted as stop:
        when = "" if stop.time is None else f" at t = {stop.time:.9g} s"
        print(f"mcosim: run interrupted by {stop.signal_name}{when}", file=sys.stderr)
        print(f"mcosim: results up to there are in {out / 'results.csv'}", file=sys.stderr)
        return 128 + stop.signum
    except SimulationError as error:
        print(f"mcosim: run failed: {error}", file=sys.stderr)
        if hasattr(error, "summary_error"):
            print(f"mcosim: {error.summary_error}", file=sys.stderr)
        print(f"mcosim: results up to the failure are in {out / 'results.csv'}",
              file=sys.stderr)
        return EXIT_FAILED_RUN
    if not quiet:
        written = [out / "results.csv", out / "summary.json", *(out / p for p in summary["plots"])]
        print(f"wrote {', '.join(map(str, written))}")
        if summary["status"] == "terminated":
            print(f"terminated: component {summary['terminated_by']!r} asked to end the "
                  f"simulation at t = {summary['terminated_at_s']:.9g} s")
        if "plots_skipped" in summary:
            print(f"no plots: {summary['plots_skipped']}")
        print(json.dumps(summary.get("figures", {}), indent=2))
    return 0


def _out(args, default) -> Path:
    """The run's output folder (``--out`` or ``default``), created and checked writable
    before anything is built (:func:`orchestrator.runs.outputs.output_folder`)."""
    from ..runs.outputs import output_folder
    return output_folder(args.out or default)


def cmd_run(args) -> int:
    from ..scenarios import get
    get(args.scenario)  # an unknown name is refused before any folder is made
    out = _out(args, Path("runs") / args.scenario)
    scenario, system = _scenario_system(args.scenario, args)
    return _run(system, out, scenario, args)


def cmd_analyze(args) -> int:
    from ..scenarios import get
    from ..studies.flexlink_analysis import analyze_flexlink
    if args.model != "flexlink":
        raise ConfigurationError(f"analyze: unknown model {args.model!r}; valid: flexlink")
    scenario = get("flexlink-pc")
    design = {p.name: p.default for p in scenario.design_parameters}
    given = _assignments(args)
    for name, value in given:
        if name not in design:
            raise ConfigurationError(f"analyze flexlink: unknown parameter {name!r}; valid: "
                                     f"{', '.join(sorted(design))}")
        design[name] = design_value(scenario, name, value)
    out = _out(args, "runs/analysis-flexlink")
    try:
        analysis = analyze_flexlink(design, out)
    except ValueError as error:  # the model's own check of a design value's range
        settings = " ".join(f"--set {n}={v}" for n, v in given)
        raise ConfigurationError(f"analyze flexlink {settings}: {error}".replace("  ", " ")
                                 ) from None
    summary = {k: analysis[k] for k in ("natural_frequencies_hz", "clamped_frequencies_hz",
                                        "rhp_zeros", "stable_Kd_ranges")}
    summary["closed_loop_stable"] = analysis["closed_loop"]["stable"]
    print(json.dumps(summary, indent=2))
    print(f"wrote {out.absolute() / 'analysis.json'}, bode.png and pole_zero.png")
    return 0 if all(c["agrees"] for c in analysis["fmu_cross_check"]) else EXIT_FAILED_RUN


def cmd_crosscheck(args) -> int:
    """``mcosim crosscheck``: the table and crosscheck.csv; 1 if a tool's state outputs
    differ from our run of its algorithm (status ``differs``)."""
    from ..interop.crosscheck import crosscheck
    from ..interop.report import markdown_table
    from ..scenarios import SCENARIOS
    names = args.scenarios or list(SCENARIOS)
    for name in names:
        if name not in SCENARIOS:
            from ..core.errors import unknown_name
            raise unknown_name("scenario", name, SCENARIOS)
    out = Path(args.out or "runs/crosscheck")
    rows = crosscheck(names, out, stop=args.stop, build=args.build)
    print(markdown_table(rows))
    print(f"wrote {out.absolute() / 'crosscheck.csv'}")
    differing = [f"{r['scenario']} in {r['tool']}" for r in rows if r["status"] == "differs"]
    if differing:
        print(f"the state outputs differ from our run of the same algorithm: "
              f"{', '.join(differing)}", file=sys.stderr)
    return 1 if differing else 0


def cmd_coupling_study(args) -> int:
    from ..studies.coupling_study import contact_study, markdown_table
    out = Path(args.out or "runs/coupling-study")
    rows = contact_study(out=out)
    print(markdown_table(rows))
    print(f"wrote {out.absolute() / 'coupling_study.csv'}")
    return 0


def cmd_external_env(args) -> int:
    from ..interop.external_env import shell_lines
    print(shell_lines())
    return 0


def cmd_export_ssp(args) -> int:
    from ..io.ssp import write_ssp
    _, system = _scenario_system(args.scenario, args)
    path = write_ssp(system, args.file)
    print(f"wrote {Path(path).absolute()}")
    return 0


def cmd_export_container(args) -> int:
    import tempfile

    from ..io.container import build_container
    _, system = _scenario_system(args.scenario, args)
    target = Path(args.file)
    if target.suffix != ".fmu":
        raise ConfigurationError(f"the container file {target} must end in .fmu")
    with tempfile.TemporaryDirectory(prefix="mcosim-container-") as folder:
        built = build_container(system, folder, name=target.stem)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(str(built), target)
    print(f"wrote {Path(target).absolute()}")
    return 0


def cmd_run_ssp(args) -> int:
    from ..io.ssp import open_ssp
    from ..scenarios import SCENARIOS
    with open_ssp(args.file, resolver=fmus_of_build(args.build)) as system:
        out = _out(args, Path("runs") / Path(args.file).stem)  # before any FMU is built
        system.fmi_version = int(args.fmi_version or 2)
        _apply_replacements(system, args)  # swapped-in types of ours: from --build
        system.resolve()
        apply_overrides(system, _assignments(args))
        _apply_run_settings(system, args)
        scenario = SCENARIOS.get(system.scenario) if system.scenario else None
        return _run(system, out, scenario, args)




def _cell(value) -> str:
    """A table cell: floats to 6 digits, a message of several lines on one."""
    if value is None:
        return ""
    return f"{value:.6g}" if isinstance(value, float) else " ".join(str(value).split())


def cmd_sweep(args) -> int:
    """``mcosim sweep``: run the sweep, print a short table and the path of sweep.csv.

    Returns 0 when every run succeeded, 1 when any failed; an invalid grid raises
    :class:`~orchestrator.core.errors.ConfigurationError` (the command line reports it).
    """
    from ..runs.sweep import parse_grid, sweep
    grid = parse_grid(args.grid)
    rows = sweep(args.scenario, grid, args.out, workers=args.workers,
                 scheduler=args.scheduler, progress=not args.quiet, stop=args.stop,
                 build=args.build)
    columns = ["index", *grid, "status", "wall_time_s", "error"]
    table = [columns] + [[_cell(row[c]) for c in columns] for row in rows]
    widths = [max(len(line[j]) for line in table) for j in range(len(columns) - 1)]
    for line in table:
        print("  ".join(cell.ljust(w) for cell, w in zip(line, widths)) + "  " + line[-1])
    failed = sum(row["status"] != "ok" for row in rows)
    print(f"{len(rows)} runs, {failed} failed; wrote {Path(args.out).absolute() / 'sweep.csv'}")
    return 0 if failed == 0 else 1

"""The ``mcosim`` command line: build, validate, list, show, run, export-ssp, run-ssp."""
from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path
from typing import List, Optional

from .errors import ConfigurationError, SimulationError

EXIT_FAILED_RUN = 1
EXIT_BAD_INPUT = 2


def parse_value(text: str):
    """A command-line value (``--set``, ``--grid``): an int, a float, else the text."""
    try:
        number = float(text)
    except ValueError:
        return text
    return int(number) if text.strip().lstrip("+-").isdigit() else number


def _parse_assignment(text: str):
    name, eq, value = text.partition("=")
    if not eq or not name:
        raise ConfigurationError(f"--set expects NAME=VALUE, got {text!r}")
    return name, parse_value(value)


def _assignments(args) -> list:
    return [_parse_assignment(a) for a in getattr(args, "set", None) or []]


def _apply_replacements(system, args) -> None:
    from .swap import apply_swap
    for text in getattr(args, "replace", None) or []:
        name, eq, fmu = text.partition("=")
        if not eq or not name or not fmu:
            raise ConfigurationError(f"--replace expects NAME=FMU_OR_TYPE, got {text!r}")
        system.replace(name, fmu)
    for path in getattr(args, "swap", None) or []:
        apply_swap(system, path)


def _apply_overrides(system, args) -> None:
    """Apply ``--set`` and the run settings to an imported (exported) system, whose
    design parameters are fixed."""
    for name, value in _assignments(args):
        if name in system.design:
            raise ConfigurationError(
                f"{name} is a design parameter of scenario {system.scenario!r}: it is fixed "
                f"in an exported system; export again with --set {name}=VALUE")
        system.set(name, value)
    _apply_run_settings(system, args)


def _apply_run_settings(system, args) -> None:
    if getattr(args, "step", None) is not None:
        system.step = args.step
    if getattr(args, "stop", None) is not None:
        system.stop = args.stop
    if getattr(args, "algorithm", None) is not None:
        system.algorithm = args.algorithm


def scenario_system(scenario, values, fmi_version: int = 2, replace=None):
    """The resolved system of ``scenario`` with ``values`` set as ``--set`` sets them:
    design parameters into the build, the others (system or component parameters) by
    :meth:`~orchestrator.system.System.set`; ``replace(system)`` swaps components before
    the system is resolved."""
    design = {p.name for p in scenario.design_parameters}
    system = scenario.system(**{n: v for n, v in values.items() if n in design})
    system.fmi_version = fmi_version
    if replace is not None:
        replace(system)
    system.resolve()
    for name, value in values.items():
        if name not in design:
            system.set(name, value)
    return system


def _scenario_system(name: str, args=None):
    from .scenarios import get
    scenario = get(name)
    if args is None:
        return scenario, scenario.system()
    system = scenario_system(scenario, dict(_assignments(args)),
                             int(getattr(args, "fmi_version", None) or 2),
                             lambda s: _apply_replacements(s, args))
    _apply_run_settings(system, args)
    return scenario, system


def cmd_build(args) -> int:
    from .fmu_build import default_fmu_dir, ensure_fmus
    version = int(args.fmi_version)
    out = Path(args.out) if args.out else default_fmu_dir(version)
    ensure_fmus(out=out, force=args.force, fmi_version=version,
                report=lambda name, built: print(f"{'built  ' if built else 'current'} "
                                                  f"{out / (name + '.fmu')}"))
    return 0


def cmd_validate(args) -> int:
    from .fmu_build import FMI_VERSIONS, default_fmu_dir, ensure_fmus
    from .validation import fmutool_available, validate
    if args.dir:
        folders = [Path(args.dir)]
    else:
        versions = [int(args.fmi_version)] if args.fmi_version else FMI_VERSIONS
        folders = []
        for version in versions:
            folders.append(default_fmu_dir(version))
            ensure_fmus(out=folders[-1], fmi_version=version)
    files = [path for folder in folders for path in sorted(folder.glob("*.fmu"))]
    if not files:
        print(f"no FMU in {', '.join(str(f) for f in folders)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    total = 0
    for path in files:
        problems = validate(path)
        total += len(problems)
        print(f"{'OK     ' if not problems else 'PROBLEM'} {path}")
        for problem in problems:
            print(f"    {problem}")
    checks = "fmpy, conventions" + (", fmutool -check" if fmutool_available() else
                                    " (fmutool not installed)")
    print(f"{len(files)} FMUs checked ({checks}): {total} problems")
    return 0 if total == 0 else EXIT_FAILED_RUN


def cmd_fmus(args) -> int:
    from .fmu_build import ensure_fmus
    from .fmu_interface import FmuInterface
    paths = ensure_fmus()
    print("\n\n".join(FmuInterface.read(path).markdown() for path in paths.values()))
    return 0


def cmd_list(args) -> int:
    from .scenarios import SCENARIOS
    width = max(len(n) for n in SCENARIOS)
    for name, scenario in SCENARIOS.items():
        print(f"{name:<{width}}  {scenario.description}")
    return 0


def describe(system, scenario=None) -> str:
    """A readable listing of a resolved system (used by ``mcosim show``)."""
    lines = [f"system {system.name}: {system.description}".rstrip(": "),
             f"  step {system.step:g} s, stop {system.stop:g} s, algorithm {system.algorithm}",
             "", "components:"]
    values = system.component_parameters()
    for name, component in system.components.items():
        interface = system.interfaces[name]
        rate = f", step x{component.step_multiple}" if component.step_multiple != 1 else ""
        lines.append(f"  {name}: {interface.model_identifier}{rate}  ({interface.description})")
        for port in interface.ports.values():
            if port.causality != "parameter":
                continue
            value = values[name].get(port.name, port.start)
            unit = f" {port.unit}" if port.unit and port.unit != "1" else ""
            marker = "" if port.name not in values[name] else "  (set)"
            lines.append(f"      {port.name} = {value}{unit}   default {port.start}{marker}"
                         f"   {port.description}")
    lines += ["", "connections:"]
    for c in system.connections:
        lines.append(f"  {c.source} -> {c.destination}")
    lines += ["", "system parameters (--set NAME=VALUE):"]
    for p in system.parameters.values():
        unit = f" {p.unit}" if p.unit else ""
        lines.append(f"  {p.name} = {p.value}{unit}  -> {', '.join(p.targets)}   {p.description}")
    if system.bonds:
        lines += ["", "power bonds (--energy-audit):"]
        for bond in system.bonds.values():
            size = f" x{bond.size}" if bond.size else ""
            lines.append(f"  {bond.name}: effort {bond.effort_out} -> {bond.effort_in}, flow "
                         f"{bond.flow_out} -> {bond.flow_in}{size}; {bond.convention()}"
                         + (f"   {bond.description}" if bond.description else ""))
    if scenario is not None and scenario.design_parameters:
        lines += ["", "design parameters (--set NAME=VALUE; the build derives values from them):"]
        for p in scenario.design_parameters:
            value = system.design.get(p.name, p.default)
            lines.append(f"  {p.name} = {value:g} {p.unit}   default {p.default:g}   "
                         f"{p.description}")
    return "\n".join(lines)


def cmd_show(args) -> int:
    if args.scenario.endswith(".ssp"):
        from .ssp import open_ssp
        with open_ssp(args.scenario) as system:
            print(describe(system.resolve()))
        return 0
    scenario, system = _scenario_system(args.scenario, args)
    print(describe(system, scenario))
    return 0


def _run(system, out, scenario, args) -> int:
    from .run import execute
    quiet = args.quiet
    try:
        summary = execute(system, out, scenario.summarize if scenario else None,
                          scenario.plot if scenario else None, progress=not quiet,
                          record_every=args.record_every, energy_audit=args.energy_audit,
                          coupling_pc=args.coupling_pc)
    except SimulationError as error:
        print(f"mcosim: run failed: {error}", file=sys.stderr)
        print(f"mcosim: results up to the failure are in {Path(out) / 'results.csv'}",
              file=sys.stderr)
        return EXIT_FAILED_RUN
    if not quiet:
        print(f"wrote {Path(out) / 'results.csv'}, {Path(out) / 'summary.json'} and "
              f"{', '.join(summary['plots'])}")
        print(json.dumps(summary.get("figures", {}), indent=2))
    return 0


def cmd_run(args) -> int:
    scenario, system = _scenario_system(args.scenario, args)
    return _run(system, args.out or Path("runs") / args.scenario, scenario, args)


def cmd_analyze(args) -> int:
    from .analysis import analyze_flexlink
    from .scenarios import get
    if args.model != "flexlink":
        raise ConfigurationError(f"analyze: unknown model {args.model!r}; valid: flexlink")
    design = {p.name: p.default for p in get("flexlink-pc").design_parameters}
    for name, value in _assignments(args):
        if name not in design:
            raise ConfigurationError(f"analyze flexlink: unknown parameter {name!r}; valid: "
                                     f"{', '.join(sorted(design))}")
        design[name] = value
    out = Path(args.out or "runs/analysis-flexlink")
    analysis = analyze_flexlink(design, out)
    summary = {k: analysis[k] for k in ("natural_frequencies_hz", "clamped_frequencies_hz",
                                        "rhp_zeros", "stable_Kd_ranges")}
    summary["closed_loop_stable"] = analysis["closed_loop"]["stable"]
    print(json.dumps(summary, indent=2))
    print(f"wrote {out / 'analysis.json'}, bode.png and pole_zero.png")
    return 0 if all(c["agrees"] for c in analysis["fmu_cross_check"]) else EXIT_FAILED_RUN


def cmd_crosscheck(args) -> int:
    from .crosscheck import crosscheck, markdown_table
    from .scenarios import SCENARIOS
    names = args.scenarios or list(SCENARIOS)
    for name in names:
        if name not in SCENARIOS:
            from .errors import unknown_name
            raise unknown_name("scenario", name, SCENARIOS)
    out = Path(args.out or "runs/crosscheck")
    rows = crosscheck(names, out, stop=args.stop)
    print(markdown_table(rows))
    print(f"wrote {out / 'crosscheck.csv'}")
    return 0


def cmd_coupling_study(args) -> int:
    from .coupling_study import contact_study, markdown_table
    out = Path(args.out or "runs/coupling-study")
    rows = contact_study(out=out)
    print(markdown_table(rows))
    print(f"wrote {out / 'coupling_study.csv'}")
    return 0


def cmd_external_env(args) -> int:
    from .external_env import shell_lines
    print(shell_lines())
    return 0


def cmd_export_ssp(args) -> int:
    from .ssp import write_ssp
    _, system = _scenario_system(args.scenario, args)
    path = write_ssp(system, args.file)
    print(f"wrote {path}")
    return 0


def cmd_export_container(args) -> int:
    import tempfile
    from .container import build_container
    _, system = _scenario_system(args.scenario, args)
    target = Path(args.file)
    if target.suffix != ".fmu":
        raise ConfigurationError(f"the container file {target} must end in .fmu")
    with tempfile.TemporaryDirectory(prefix="mcosim-container-") as folder:
        built = build_container(system, folder, name=target.stem)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(str(built), target)
    print(f"wrote {target}")
    return 0


def cmd_run_ssp(args) -> int:
    from .scenarios import SCENARIOS
    from .ssp import open_ssp
    with open_ssp(args.file) as system:
        system.fmi_version = int(args.fmi_version or 2)
        _apply_replacements(system, args)
        system.resolve()
        _apply_overrides(system, args)
        scenario = SCENARIOS.get(system.scenario) if system.scenario else None
        out = args.out or Path("runs") / Path(args.file).stem
        return _run(system, out, scenario, args)


def _add_run_options(parser, with_out=True) -> None:
    parser.add_argument("--set", action="append", metavar="NAME=VALUE",
                        help="set a system parameter (see 'show') or COMPONENT.PARAMETER; "
                             "repeatable")
    parser.add_argument("--step", type=float, help="base communication step h [s]")
    parser.add_argument("--stop", type=float, help="stop time [s] (a multiple of the step)")
    parser.add_argument("--algorithm", choices=["gauss-seidel", "jacobi"],
                        help="master algorithm (default: the system's, gauss-seidel)")
    parser.add_argument("--replace", action="append", metavar="NAME=FMU_OR_TYPE",
                        help="swap the FMU of component NAME (a .fmu path or one of our FMU "
                             "types); refused with the list of port mismatches")
    parser.add_argument("--swap", action="append", metavar="FILE",
                        help="a swap with its own parameters and input wiring, from a JSON "
                             "file (see README, 'Swapping components'); repeatable")
    parser.add_argument("--fmi-version", choices=["2", "3"],
                        help="build our FMU types as FMI 2.0 (default) or 3.0")
    if with_out:
        parser.add_argument("--out", help="output folder (default: runs/NAME)")
        parser.add_argument("--quiet", action="store_true", help="no progress bar or report")
        parser.add_argument("--energy-audit", action="store_true",
                            help="audit the energy every declared power bond's coupling "
                                 "generates (summary.json coupling_energy, a plot)")
        parser.add_argument("--coupling-pc", action="store_true",
                            help="a passivity observer and controller at every bond "
                                 "(implies --energy-audit)")
        parser.add_argument("--record-every", type=int, metavar="N",
                            help="stream every N-th step's row to results.csv in chunks "
                                 "during the run (flat memory for long runs)")


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(
        prog="mcosim", description="FMI co-simulation of robot-manipulator control: build and "
        "validate the FMUs, run the scenarios, export and run SSP files.")
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = sub.add_parser("build", help="build every FMU (skips those whose sources did not change)")
    p.add_argument("--out", help="folder for the FMUs (default: build/fmus of the checkout, "
                                 "or the user cache; $MCOSIM_FMU_DIR overrides)")
    p.add_argument("--force", action="store_true", help="rebuild even if up to date")
    p.add_argument("--fmi-version", choices=["2", "3"], default="2",
                   help="FMI version to build (default 2; 3 builds with pythonfmu3 into the "
                        "subfolder fmi3)")
    p.set_defaults(func=cmd_build)
    p = sub.add_parser("validate", help="validate every built FMU (fmpy, fmutool -check, "
                                        "conventions); non-zero exit on any finding")
    p.add_argument("--dir", help="folder of FMUs to check (default: the FMI 2.0 and 3.0 "
                                 "build folders, building missing FMUs first)")
    p.add_argument("--fmi-version", choices=["2", "3"],
                   help="check only the FMUs of this FMI version (default: both)")
    p.set_defaults(func=cmd_validate)
    p = sub.add_parser("fmus", help="print the ports, units, ranges and dependencies of "
                                    "every FMU as Markdown tables")
    p.set_defaults(func=cmd_fmus)
    p = sub.add_parser("list", help="list the scenarios")
    p.set_defaults(func=cmd_list)
    p = sub.add_parser("show", help="components, connections and parameters (units, "
                                    "defaults) of a scenario or an .ssp file")
    p.add_argument("scenario", metavar="SCENARIO")
    p.set_defaults(func=cmd_show)
    p = sub.add_parser("run", help="run a scenario: results.csv, summary.json, plots")
    p.add_argument("scenario", metavar="SCENARIO")
    _add_run_options(p)
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("analyze", help="linear analysis with python-control: frequencies, "
                                       "zeros, passivity, closed-loop poles, FMU cross-check")
    p.add_argument("model", metavar="MODEL", help="flexlink")
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="a flexlink design parameter (EI, rhoA, L, Me, Je, Ih, zeta, Kp, Kd)")
    p.add_argument("--out", help="output folder (default: runs/analysis-flexlink)")
    p.set_defaults(func=cmd_analyze)
    p = sub.add_parser("crosscheck", help="run scenarios' SSP in fmpy and ecos (Python API "
                                          "and command line) and compare with our master")
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO", help="default: all")
    p.add_argument("--stop", type=float, help="shorten every run to this stop time [s]")
    p.add_argument("--out", help="output folder for crosscheck.csv (default: runs/crosscheck)")
    p.set_defaults(func=cmd_crosscheck)
    p = sub.add_parser("external-env", help="print the environment a non-Python FMI host "
                                            "needs for our FMUs (LD_PRELOAD, PYTHONPATH, ...)")
    p.set_defaults(func=cmd_external_env)
    p = sub.add_parser("coupling-study", help="the contact coupling's generated energy "
                                              "against the step, with and without the "
                                              "coupling PC (force-case2)")
    p.add_argument("--out", help="output folder (default: runs/coupling-study)")
    p.set_defaults(func=cmd_coupling_study)
    p = sub.add_parser("export-ssp", help="write a scenario with its FMUs as SSP 1.0")
    p.add_argument("scenario", metavar="SCENARIO")
    p.add_argument("file", metavar="FILE.ssp")
    _add_run_options(p, with_out=False)
    p.set_defaults(func=cmd_export_ssp)
    p = sub.add_parser("export-container", help="pack a scenario's FMUs into one FMU "
                                                "Container (fmucontainer; Jacobi, one step)")
    p.add_argument("scenario", metavar="SCENARIO")
    p.add_argument("file", metavar="FILE.fmu")
    _add_run_options(p, with_out=False)
    p.set_defaults(func=cmd_export_container)
    p = sub.add_parser("run-ssp", help="run an SSP file: results.csv, summary.json, plots")
    p.add_argument("file", metavar="FILE.ssp")
    _add_run_options(p)
    p.set_defaults(func=cmd_run_ssp)
    from .sweep import configure_parser as configure_sweep
    configure_sweep(sub.add_parser("sweep", help="run a scenario over a parameter grid on Dask "
                                                 "(local cluster or --scheduler)"))
    return top


def main(argv: Optional[List[str]] = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigurationError as error:
        print(f"mcosim: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())

"""The ``mcosim`` argument parser: every command, its arguments and their help."""
from __future__ import annotations

import argparse
import math
from importlib import metadata

from ..build import BUILDS
from ..core.values import shortened
from . import commands


def _number(text: str, what: str, accepts) -> float:
    """``text`` as a finite float that ``accepts``, else an argparse error saying ``what``
    the option takes (argparse prints it with the option's name and exits 2)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or not accepts(value):
        raise argparse.ArgumentTypeError(f"takes {what}, got {shortened(repr(text))}")
    return value


def step_seconds(text: str) -> float:
    """``--step``: a finite number > 0 [s]."""
    return _number(text, "a finite number of seconds > 0", lambda v: v > 0)


def stop_seconds(text: str) -> float:
    """``--stop``: a finite number >= 0 [s]."""
    return _number(text, "a finite number of seconds >= 0", lambda v: v >= 0)


def count(text: str) -> int:
    """``--record-every``, ``--workers``: an integer >= 1."""
    digits = text.strip().lstrip("+")
    if not digits.isdigit() or int(digits) < 1:
        raise argparse.ArgumentTypeError(f"takes an integer >= 1, got {shortened(repr(text))}")
    return int(digits)


def _version() -> str:
    try:
        return metadata.version("manipulator-cosim")
    except metadata.PackageNotFoundError:  # a checkout on PYTHONPATH, not installed
        return "unknown (not installed)"


def _add_run_options(parser, with_out=True) -> None:
    parser.add_argument("--set", action="append", metavar="NAME=VALUE",
                        help="set a system parameter (see 'show') or COMPONENT.PARAMETER; "
                             "repeatable")
    parser.add_argument("--step", type=step_seconds,
                        help="base communication step h [s], finite and > 0")
    parser.add_argument("--stop", type=stop_seconds,
                        help="stop time [s] (a multiple of the step), finite and >= 0")
    parser.add_argument("--algorithm", choices=["gauss-seidel", "jacobi"],
                        help="master algorithm (default: the system's, gauss-seidel)")
    parser.add_argument("--replace", action="append", metavar="NAME=FMU_OR_TYPE",
                        help="swap the FMU of component NAME (a .fmu path or one of our FMU "
                             "types); refused with the list of port mismatches")
    parser.add_argument("--swap", action="append", metavar="FILE",
                        help="a swap with its own parameters and input wiring, from a JSON "
                             "file (see docs/swapping.md); repeatable")
    parser.add_argument("--fmi-version", choices=["2", "3"],
                        help="build our FMU types as FMI 2.0 (default) or 3.0")
    _add_build(parser)
    if with_out:
        parser.add_argument("--out", help="output folder (default: runs/NAME)")
        parser.add_argument("--quiet", action="store_true", help="no progress bar or report")
        parser.add_argument("--energy-audit", action="store_true",
                            help="audit the energy every declared power bond's coupling "
                                 "generates (summary.json coupling_energy, a plot)")
        parser.add_argument("--coupling-pc", action="store_true",
                            help="a passivity observer and controller at every bond "
                                 "(implies --energy-audit)")
        parser.add_argument("--record-every", type=count, metavar="N",
                            help="record every N-th step's row (N >= 1) and the last "
                                 "step's (default: every step); rows are streamed to "
                                 "results.csv during the run")
        parser.add_argument("--isolate", nargs="*", metavar="NAME",
                            help="run these components' FMUs (with no NAME: all) in "
                                 "processes of their own: a crash, exit or hang becomes "
                                 "a named failure with every row kept (each FMI call "
                                 "then costs a round trip between processes)")


def _add_build(parser) -> None:
    parser.add_argument("--build", choices=list(BUILDS), default=BUILDS[0],
                        help="which build of our FMU types to run: the pythonfmu builds "
                             "(default) or the native C builds where a type has one (the "
                             "others stay pythonfmu; the run's notes say which)")


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(
        prog="mcosim", description="FMI co-simulation of robot-manipulator control: build and "
        "validate the FMUs, run the scenarios, export and run SSP files.")
    top.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = sub.add_parser("build", help="build every FMU (skips those whose sources did not change)")
    p.add_argument("--out", help="folder for the FMUs (default: build/fmus of the checkout, "
                                 "or the user cache; $MCOSIM_FMU_DIR overrides)")
    p.add_argument("--force", action="store_true", help="rebuild even if up to date")
    p.add_argument("--fmi-version", choices=["2", "3"], default="2",
                   help="FMI version to build (default 2; 3 builds with pythonfmu3 into the "
                        "subfolder fmi3)")
    p.add_argument("--native", action="store_true",
                   help="also build the native C FMUs (no Python in the host) of the models "
                        "that have one, as the same FMI version, into the subfolder native")
    p.set_defaults(func=commands.cmd_build)
    p = sub.add_parser("validate", help="validate FMUs: what would stop them running in our "
                                        "master, fmpy, fmutool -check, and our conventions "
                                        "on our FMUs; exit 1 if an FMU cannot run or one "
                                        "of ours has a finding")
    p.add_argument("--dir", help="folder of FMUs to check, ours or anyone's (default: the "
                                 "FMI 2.0 and 3.0 build folders, building missing FMUs "
                                 "first)")
    p.add_argument("--fmi-version", choices=["2", "3"],
                   help="check only the FMUs of this FMI version (default: both)")
    p.set_defaults(func=commands.cmd_validate)
    p = sub.add_parser("fmus", help="print the ports, units, ranges and dependencies of "
                                    "every FMU as Markdown tables")
    p.add_argument("--write", metavar="FILE",
                   help="write the FMU reference page (e.g. docs/fmus.md) instead")
    p.set_defaults(func=commands.cmd_fmus)
    p = sub.add_parser("list", help="list the scenarios")
    p.set_defaults(func=commands.cmd_list)
    p = sub.add_parser("show", help="components with their settable variables (parameters, "
                                    "unconnected inputs: type, unit, start, range), "
                                    "connections and parameters of a scenario or an .ssp "
                                    "file")
    p.add_argument("scenario", metavar="SCENARIO")
    p.set_defaults(func=commands.cmd_show)
    p = sub.add_parser("run", help="run a scenario: results.csv, summary.json, plots")
    p.add_argument("scenario", metavar="SCENARIO")
    _add_run_options(p)
    p.set_defaults(func=commands.cmd_run)
    p = sub.add_parser("analyze", help="linear analysis with python-control: frequencies, "
                                       "zeros, passivity, closed-loop poles, FMU cross-check")
    p.add_argument("model", metavar="MODEL", help="flexlink")
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="a flexlink design parameter (EI, rhoA, L, Me, Je, Ih, zeta, Kp, Kd)")
    p.add_argument("--out", help="output folder (default: runs/analysis-flexlink)")
    p.set_defaults(func=commands.cmd_analyze)
    p = sub.add_parser("crosscheck", help="run scenarios' SSP in fmpy and ecos (Python API "
                                          "and command line) and compare with our master")
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO", help="default: all")
    p.add_argument("--stop", type=stop_seconds,
                   help="shorten every run to this stop time [s], finite and >= 0")
    p.add_argument("--out", help="output folder for crosscheck.csv (default: runs/crosscheck)")
    _add_build(p)
    p.set_defaults(func=commands.cmd_crosscheck)
    p = sub.add_parser("external-env", help="print the environment a non-Python FMI host "
                                            "needs for our FMUs (LD_PRELOAD, PYTHONPATH, ...)")
    p.set_defaults(func=commands.cmd_external_env)
    p = sub.add_parser("coupling-study", help="the contact coupling's generated energy "
                                              "against the step, with and without the "
                                              "coupling PC (force-case2)")
    p.add_argument("--out", help="output folder (default: runs/coupling-study)")
    p.set_defaults(func=commands.cmd_coupling_study)
    p = sub.add_parser("export-ssp", help="write a scenario with its FMUs as SSP 1.0")
    p.add_argument("scenario", metavar="SCENARIO")
    p.add_argument("file", metavar="FILE.ssp")
    _add_run_options(p, with_out=False)
    p.set_defaults(func=commands.cmd_export_ssp)
    p = sub.add_parser("export-container", help="pack a scenario's FMUs into one FMU "
                                                "Container (fmucontainer; Jacobi, one step)")
    p.add_argument("scenario", metavar="SCENARIO")
    p.add_argument("file", metavar="FILE.fmu")
    _add_run_options(p, with_out=False)
    p.set_defaults(func=commands.cmd_export_container)
    p = sub.add_parser("run-ssp", help="run an SSP file: results.csv, summary.json, plots")
    p.add_argument("file", metavar="FILE.ssp")
    _add_run_options(p)
    p.set_defaults(func=commands.cmd_run_ssp)
    _add_sweep(sub.add_parser("sweep", help="run a scenario over a parameter grid on Dask "
                                                 "(local cluster or --scheduler)"))
    return top




def _add_sweep(parser) -> None:
    """Add the arguments of ``mcosim sweep`` to the argparse (sub)parser ``parser``."""
    parser.add_argument("scenario", metavar="SCENARIO")
    parser.add_argument("--grid", action="append", required=True, metavar="NAME=v1,v2,...",
                        help="values of a design parameter, system parameter or "
                             "COMPONENT.PARAMETER (as --set takes it); repeatable: the "
                             "sweep runs every combination")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=count, default=2,
                       help="worker processes of the local Dask cluster (default 2)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on an existing Dask scheduler instead of a local cluster")
    parser.add_argument("--stop", type=stop_seconds,
                        help="stop time of every run [s], finite and >= 0")
    _add_build(parser)
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="output folder: runs/<index>/ per run and sweep.csv")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=commands.cmd_sweep)

"""The cross-check's rows in words: ``crosscheck.csv`` and the Markdown table of the docs.

A row carries its reasons as data (:class:`~orchestrator.interop.reasons.Reason`); here,
last, they become prose: the ``notes`` column (:func:`notes`, every reason in full) and
the table's cells (:func:`markdown_table`, the reason a tool was not run or failed in
short). A row that was compared (status ``ok``, or ``differs`` where its state outputs
differ from our run of the tool's algorithm) says in its notes the step, the stop time
and the reasons of its scenario (:data:`~orchestrator.interop.reasons.SCENARIO_CODES`)
first; a row that was not says only why.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Dict, List, Mapping, Sequence

from ..io import tables
from .reasons import SCENARIO_CODES, Reason

#: The columns of ``crosscheck.csv``; ``reasons`` holds the codes, ``;``-separated.
COLUMNS = ("scenario", "tool", "algorithm", "status", "compared_with", "max_relative_difference",
           "worst_variable", "state_outputs", "with_tool_conventions", "vs_gauss_seidel", "rows",
           "alignment", "notes", "reasons")

#: The statuses of a row whose tool ran and was compared.
COMPARED = ("ok", "differs")

#: The algorithm of each row's master, in short, for the table.
SHORT_ALGORITHMS = {
    "mcosim": "Gauss-Seidel (ours)",
    "fmpy": "Jacobi, inputs 0.0 at the first step",
    "ecospy": "Jacobi, recorded outputs refreshed",
    "ecos-cli": "Jacobi, recorded outputs refreshed",
    "fmucontainer": "Jacobi (container's parallel mode)",
}


def _multi_rate(d) -> str:
    listing = ", ".join(f"{n} (every {m} steps in the scenario)"
                        for n, m in d["multiples"].items())
    return (f"single-rate variant: {listing} stepped at the base step {d['step']:g} s, "
            f"as SSP 1.0 can express")


def _explained_failure(d) -> str:
    text = f"explained: our Jacobi master with the tool's conventions fails the same way: " \
           f"{d['failure']}"
    return text + (f" FMU log: {d['log']}" if d["log"] else "")


def _state_outputs_differ(d) -> str:
    if d["relative"] is None:
        return "the state outputs could not be compared: our run of the tool's algorithm failed"
    return (f"the physics differs: state output {d['variable']} differs by "
            f"{d['relative']:.3g} relative from our master's run of the tool's algorithm")


def _time_rounding_samples(d) -> str:
    times = ", ".join(f"{t:g}" for t in d["times"])
    return (f"the worst, {d['variable']}, is {len(d['times'])} sample(s) at t = {times} s "
            f"where that output jumps in time: our n h and the tool's t += h fall on either "
            f"side (without them {d['variable']} differs by {d['without']:.3g})")


def _time_keeping(d) -> str:
    return (f"the time keeping alone (our Jacobi with t += h against ours with n h) "
            f"accounts for {d['relative']:.3g}"
            + (f" (worst {d['variable']})" if d["relative"] > 0 else ""))


def _tool_conventions(d) -> str:
    ours = ("inputs 0.0 at the first step, " if d["family"] == "fmpy" else
            "outputs refreshed after the exchange, ")
    resolution = (f"; values printed with 6 decimals: only differences beyond "
                  f"{d['resolution']:g} count)" if d["resolution"] else ")")
    return (f"with the tool's conventions (ours: {ours}t += h) the worst is {d['variable']} "
            f"(max |difference| {d['absolute']:.2g}{resolution}")


#: Each reason in full, as the ``notes`` column says it: code -> text of its detail.
DESCRIPTIONS: Dict[str, Callable[[Mapping[str, object]], str]] = {
    "multi-rate": _multi_rate,
    "ours-failed": lambda d: (f"ours fails at t = {d['time']:.6g} s ({d['failure']}); every "
                              f"tool compared up to t = {d['compared_until']:.6g} s"),
    "fmpy-string-parameter": lambda d: (
        f"String parameter {d['parameter']} = {d['value']!r} (start {d['start']!r}): fmpy's "
        f"simulate_ssp cannot set String variables (set_value raises 'Unsupported type: "
        f"String')"),
    "fmpy-unconnected-input": lambda d: (
        f"unconnected input {d['input']} = {d['value']}: fmpy's simulate_ssp sets every "
        f"input connector without a connection to 0.0 at every step"),
    "fmpy-prefix-names": lambda d: (
        f"component names {d['prefix']!r} and {d['name']!r}: fmpy's set_parameters matches "
        f"parameters by the prefix {d['prefix']!r} without the dot"),
    "tool-unavailable": lambda d: d["message"],
    "tool-failed": lambda d: d["message"],
    "explained-failure": _explained_failure,
    "ours-with-conventions-failed": lambda d: (
        f"the tool ran, but our Jacobi master with its conventions failed: {d['failure']}"),
    "fmpy-string-defaults-left-out": lambda d: (
        "String parameters equal to the FMU's start value left out of fmpy's parameter "
        "set: " + ", ".join(d["parameters"])),
    "ecos-teardown-crash": lambda d: (
        f"ecos crashed with {d['signal']} after the simulation had terminated and written "
        f"its CSV (in Py_FinalizeEx, called by pythonfmu when the FMU libraries are "
        f"unloaded); the results are complete"),
    "fmpy-zero-first-inputs": lambda d: ("difference to our Jacobi: fmpy's first step runs "
                                         "on zero inputs (no initial propagation)"),
    "ecos-refreshed-outputs": lambda d: ("difference to our Jacobi: ecos records feedthrough "
                                         "outputs refreshed from the current inputs"),
    "state-outputs-differ": _state_outputs_differ,
    "time-rounding-samples": _time_rounding_samples,
    "time-keeping": _time_keeping,
    "tool-conventions": _tool_conventions,
    "vs-gauss-seidel": lambda d: f"vs our Gauss-Seidel the worst is {d['variable']}",
}

#: The reasons a table cell says shorter than :data:`DESCRIPTIONS`.
BRIEFS: Dict[str, Callable[[Mapping[str, object]], str]] = {
    "fmpy-string-parameter": lambda d: (f"String parameter {d['parameter']} = {d['value']!r} "
                                        f"(start {d['start']!r}) (fmpy cannot set strings)"),
    "fmpy-unconnected-input": lambda d: (f"unconnected input {d['input']} = {d['value']} "
                                         f"(fmpy zeroes it)"),
}


def describe(reason: Reason) -> str:
    """``reason`` in full, as the ``notes`` column says it.

    Parameters
    ----------
    reason
        A reason of a row.

    Returns
    -------
    str
        Its text.
    """
    return DESCRIPTIONS[reason.code](reason.detail)


def _brief(reason: Reason) -> str:
    return BRIEFS.get(reason.code, DESCRIPTIONS[reason.code])(reason.detail)


def _own(row: Mapping[str, object]) -> List[Reason]:
    """The reasons of the row's tool (those of its scenario left out)."""
    return [r for r in row["reasons"] if r.code not in SCENARIO_CODES]


def _reason(row: Mapping[str, object], code: str):
    return next((r for r in row["reasons"] if r.code == code), None)


def notes(row: Mapping[str, object]) -> str:
    """The ``notes`` column of a row: its reasons in full.

    Parameters
    ----------
    row
        A row of :func:`~orchestrator.interop.crosscheck.crosscheck`.

    Returns
    -------
    str
        A compared row: ``step ..., stop ...``, the reasons of its scenario and its own;
        one not run: ``not run:`` and why; one that failed: why.
    """
    if row["status"] == "not run":
        return "not run: " + "; ".join(describe(r) for r in _own(row))
    if row["status"] not in COMPARED:
        return "; ".join(describe(r) for r in _own(row))
    parts = [f"step {row['step']:g} s, stop {row['stop']:g} s"]
    parts += [describe(r) for r in row["reasons"]]
    if row["tool"] == "mcosim":
        parts.append("how far the two algorithms of ours differ")
    return "; ".join(parts)


def write_table(rows: Sequence[Mapping[str, object]], path) -> Path:
    """Write ``crosscheck.csv``.

    Parameters
    ----------
    rows
        The rows of :func:`~orchestrator.interop.crosscheck.crosscheck`.
    path
        The file to write.

    Returns
    -------
    Path
        ``path``; columns :data:`COLUMNS`, numbers with 3 significant digits.
    """
    written = [{**row, "notes": notes(row), "reasons": ";".join(r.code for r in row["reasons"])}
             for row in rows]
    return tables.write_csv(written, path, COLUMNS, cell=tables.general)


def _difference_cell(row: Mapping[str, object]) -> str:
    """The difference to our Jacobi and its worst variable; for a row not compared, why."""
    if row["status"] in COMPARED:
        return f"{tables.general(row['max_relative_difference'])} ({row['worst_variable']})"
    if row["status"] == "not run":
        return "not run: " + "; ".join(_brief(r) for r in _own(row))
    explained = _reason(row, "explained-failure")
    if explained is None:
        return notes(row)
    failed = _reason(row, "tool-failed").detail
    call = f" ({failed['call']} {failed['status']})" if failed.get("call") else ""
    return f"fails{call}; so does our Jacobi with its conventions: {explained.detail['cause']}"


def _tool_column(key: str) -> Callable[[Mapping[str, object]], str]:
    """A difference of a tool's row (empty for ours and for a row not compared)."""
    return lambda row: (tables.general(row[key])
                        if row["status"] in COMPARED and row["tool"] != "mcosim" else "")


#: The columns of :func:`markdown_table`.
TABLE = (
    tables.Column("scenario", lambda r: f"`{r['scenario']}`" + (
        " (single-rate)" if _reason(r, "multi-rate") else "")),
    tables.Column("tool", lambda r: r["tool"]),
    tables.Column("algorithm", lambda r: SHORT_ALGORITHMS.get(r["tool"], "")),
    tables.Column("max rel. difference vs our Jacobi (worst)", _difference_cell),
    tables.Column("state outputs vs ours, same algorithm", lambda r: (
        _tool_column("state_outputs")(r) + (" (DIFFERS)" if r["status"] == "differs" else ""))),
    tables.Column("with the tool's conventions", _tool_column("with_tool_conventions")),
    tables.Column("vs our Gauss-Seidel", _tool_column("vs_gauss_seidel")),
)


def markdown_table(rows: Sequence[Mapping[str, object]]) -> str:
    """The table of the docs: scenario | tool | algorithm | max rel. difference vs our
    Jacobi (worst variable) | state outputs vs our run of the tool's algorithm | with the
    tool's conventions | vs our Gauss-Seidel.

    Parameters
    ----------
    rows
        The rows of :func:`~orchestrator.interop.crosscheck.crosscheck`.

    Returns
    -------
    str
        The table (columns :data:`TABLE`); a scenario cross-checked as its single-rate
        variant is marked so, a row not run or failed says why in short.
    """
    return tables.markdown_table(rows, TABLE)

"""Run a system into an output folder: ``results.csv``, ``summary.json`` and plots.

``results.csv`` has the columns ``time`` and ``component.variable`` for every recorded
output, one row per communication step, written with 17 significant digits so that two
runs can be compared bit for bit. ``summary.json`` records the run (system, algorithm,
step, stop, step order, ``wall_time_s`` of the stepping loop alone, ``realtime_factor``,
the system-level parameter values, ``status``) and the scenario's key figures. When a
component fails, everything recorded up to the failure is still written and the summary
says which component failed, in which call, when, and why, with the scenario's figures
computed on what was recorded.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Callable, Optional


from .errors import SimulationError
from .master import Master
from .recorder import Results, write_csv
from .system import System


def plot_outputs(results: Results, out: Path, title: str) -> Path:
    """A generic figure: one panel per component with all its recorded outputs."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = {}
    for j, name in enumerate(results.names):
        groups.setdefault(name.split(".", 1)[0], []).append(j)
    fig, axes = plt.subplots(len(groups), 1, figsize=(8, 2.6 * len(groups)), sharex=True,
                             squeeze=False)
    for ax, (component, columns) in zip(axes[:, 0], groups.items()):
        for j in columns[:12]:
            ax.plot(results.time, results.data[:, j], label=results.names[j].split(".", 1)[1])
        ax.set_title(component, fontsize=9)
        ax.legend(fontsize=6, ncol=3, loc="best")
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    path = Path(out) / "outputs.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def execute(system: System, out, summarize: Optional[Callable] = None,
            plot: Optional[Callable] = None, progress: bool = True,
            record_every: Optional[int] = None) -> dict:
    """Run ``system`` and write its results into ``out``; returns the summary.

    With ``record_every`` the rows of every ``record_every``-th step are streamed to
    ``results.csv`` in chunks during the run (memory stays flat); the figures and plots
    are then computed from those rows, read back after the run. On a failure the
    partial results and the summary are written, then the
    :class:`~orchestrator.errors.SimulationError` is raised again.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    stream = record_every is not None
    csv_path = out / "results.csv"
    master = Master(system.resolve(), every=record_every or 1,
                    stream_to=csv_path if stream else None)
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=master.n_steps, unit="step", desc=system.name, leave=False)

        def report(done):
            bar.update(done - bar.n)
    summary = {"system": system.name, "scenario": system.scenario,
               "algorithm": system.algorithm, "step_s": system.step, "stop_s": system.stop,
               "steps": master.n_steps, "order": master.order,
               "record_every": record_every or 1, "streamed": stream,
               "parameters": {p.name: p.value for p in system.parameters.values()}}
    try:
        results = master.run(report if bar is not None else None)
    except SimulationError as error:
        results = getattr(error, "results", None)
        summary.update(status="failed", error=str(error), failed_component=error.component,
                       failed_call=error.call, failed_at_s=error.time)
        if results is not None:
            if not stream:
                write_csv(results, csv_path)
            completed = int(round(results.time[-1] / system.step)) if len(results.time) else 0
            summary.update(steps_completed=completed,
                           wall_time_s=results.info.get("wall_time_s"))
            if summarize is not None and len(results.time) > 1:
                try:  # the figures up to the failure are still worth having
                    summary["figures"] = summarize(system, results)
                except Exception as problem:
                    summary["figures_error"] = str(problem)
        (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        raise
    finally:
        if bar is not None:
            bar.close()
    if not stream:
        write_csv(results, csv_path)
    summary.update(status="completed", wall_time_s=results.info["wall_time_s"],
                   realtime_factor=results.info["realtime_factor"])
    if summarize is not None:
        summary["figures"] = summarize(system, results)
    plots = plot(system, results, out) if plot is not None else [
        plot_outputs(results, out, system.name)]
    summary["plots"] = [Path(p).name for p in plots]
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary

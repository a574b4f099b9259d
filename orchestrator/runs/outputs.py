"""The output folder of a run: checked before the run, locked during it, cleared of the
previous run's files, and ``summary.json`` written as strict JSON, atomically.

* :func:`output_folder` creates the folder and proves it writable (a file is written
  and removed), so that a read-only or mistyped ``--out`` is refused before anything
  is built or run.
* :class:`OutputLock` is the file :data:`LOCK_NAME` in the folder, created with
  ``O_CREAT | O_EXCL`` and holding the pid, host and command of its run: a second run
  into the folder is refused, naming the first; a lock whose process no longer runs
  (on this host) is stale and taken over.
* :func:`clear_previous` removes what the previous run wrote (``results.csv``,
  ``summary.json``, ``fmu.log`` and the plots its summary lists), so that a failed or killed rerun
  never leaves the previous run's files beside its own.
* :func:`write_summary` writes ``summary.json`` through a temporary file and a rename:
  a reader sees the old or the new summary, never half of one. Strict JSON: a NaN or an
  infinity anywhere becomes ``null`` with its reason in ``null_reasons`` (keyed by the
  path of the value, e.g. ``figures.estimate_error``).
"""
from __future__ import annotations

import json
import os
import socket
import sys
import tempfile
import time
from pathlib import Path

from ..core.errors import ConfigurationError
from ..core.strict_json import strict_dumps

LOCK_NAME = ".mcosim.lock"
SUMMARY_NAME = "summary.json"
RESULTS_NAME = "results.csv"
FMU_LOG_NAME = "fmu.log"


def output_folder(out) -> Path:
    """``out`` created if needed and checked to be a writable folder (absolute); else a
    :class:`~orchestrator.core.errors.ConfigurationError` naming it."""
    out = Path(out).absolute()
    if out.exists() and not out.is_dir():
        raise ConfigurationError(f"--out {out} is a file, not a folder: give a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out, prefix=".mcosim-write-check-"):
            pass
    except OSError as error:
        raise ConfigurationError(f"--out {out} cannot be written: {error.strerror or error}"
                                 ) from None
    return out


def _running(pid: int, host: str) -> bool:
    """Whether process ``pid`` of ``host`` may still be running (another host's: yes)."""
    if host != socket.gethostname():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


class OutputLock:
    """The lock of an output folder for one run (a context manager)."""

    def __init__(self, folder: Path):
        self.path = Path(folder) / LOCK_NAME

    def __enter__(self) -> "OutputLock":
        record = {"pid": os.getpid(), "host": socket.gethostname(),
                  "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                  "command": " ".join(sys.argv)}
        for _ in range(2):  # a stale lock is removed once, then taken
            try:
                handle = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                holder = self._holder()
                if holder is not None and _running(holder.get("pid", -1), holder.get("host")):
                    raise ConfigurationError(
                        f"the output folder {self.path.parent} is in use by another run "
                        f"(pid {holder.get('pid')} on {holder.get('host')}, started "
                        f"{holder.get('started')}: {holder.get('command')}); wait for it "
                        f"or give another --out (a lock left by a crash: remove "
                        f"{self.path})") from None
                self.path.unlink(missing_ok=True)  # stale: its process is gone
                continue
            with os.fdopen(handle, "w") as lock:
                json.dump(record, lock)
            return self
        raise ConfigurationError(f"could not lock the output folder {self.path.parent}")

    def _holder(self):
        try:
            holder = json.loads(self.path.read_text())
        except (OSError, ValueError):
            return {"pid": -1, "host": socket.gethostname()} if self._old() else None
        return holder if isinstance(holder, dict) else None

    def _old(self) -> bool:
        """An unreadable lock (being written) counts as held for a few seconds."""
        try:
            return time.time() - self.path.stat().st_mtime > 10.0
        except OSError:
            return True

    def __exit__(self, *exc) -> None:
        self.path.unlink(missing_ok=True)


def clear_previous(folder: Path) -> None:
    """Remove the files of the run before: ``results.csv``, ``summary.json``, ``fmu.log``
    and the plots its summary lists (plain ``.png`` names in the folder only)."""
    folder = Path(folder)
    try:
        previous = json.loads((folder / SUMMARY_NAME).read_text())
        plots = previous.get("plots", []) if isinstance(previous, dict) else []
    except (OSError, ValueError):
        plots = []
    names = [RESULTS_NAME, SUMMARY_NAME, FMU_LOG_NAME] + [
        p for p in plots if isinstance(p, str) and p.endswith(".png") and Path(p).name == p]
    for name in names:
        (folder / name).unlink(missing_ok=True)


def write_summary(folder: Path, summary: dict) -> Path:
    """Write ``summary`` as ``folder/summary.json``: strict JSON
    (:func:`~orchestrator.core.strict_json.strict_dumps`), through a temporary file
    renamed over the old one."""
    text = strict_dumps(summary)
    target = Path(folder) / SUMMARY_NAME
    handle, temporary = tempfile.mkstemp(dir=target.parent, prefix=".summary-",
                                         suffix=".json")
    try:
        os.fchmod(handle, 0o644)  # mkstemp's 0o600 is for secrets
        with os.fdopen(handle, "w") as file:
            file.write(text)
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return target

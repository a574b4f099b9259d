"""Recording of outputs: in memory (one preallocated array) or streamed to CSV in chunks.

Rows are taken every ``every`` base steps (``t = t_0 + n h`` for ``n`` a multiple of
``every``). In memory, all rows are allocated up front. Streaming (``stream_to``), rows
go to the CSV file in chunks of :data:`CHUNK_ROWS` and memory stays flat however long
the run; the rows are read back from the file only when :meth:`Recorder.result` is
called. Both write the same ``results.csv`` (:func:`write_csv`'s format).

A streamed file holds whole rows only, at every instant (:class:`CsvSink`), and its
rows are written at least every :data:`CHUNK_ROWS` rows and every :data:`FLUSH_SECONDS`
of wall time: a crash or a kill of the process loses at most those, and what the file
holds is parseable. A full disk stops the recording cleanly (:class:`RecordingFailed`).
"""
from __future__ import annotations

import csv
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from .errors import ConfigurationError, unknown_name
from .observers import Observer

CSV_FORMAT = "%.17g"
#: The time column: the shortest text that reads back exactly (Python's float repr).
TIME_FORMAT = "%r"
CHUNK_ROWS = 4096
#: A streaming recorder writes its rows at least this often (wall time, checked every
#: FLUSH_CHECK_ROWS rows): a crash loses at most CHUNK_ROWS rows or this much of the run.
FLUSH_SECONDS = 1.0
FLUSH_CHECK_ROWS = 64
SCAN_ROWS = 256  # a watched recorder checks its new rows for finite values this often
#: The largest in-memory record (rows x columns x 8 bytes) a recorder allocates.
MEMORY_LIMIT_BYTES = 4 * 2 ** 30


class NonFiniteRow(Exception):
    """A watched recorder found a NaN or infinity in the row of ``time``: ``values`` are
    its recorded values, those of the output vector's entries ``positions`` (see
    :meth:`Recorder.watch`)."""

    def __init__(self, time: float, values: np.ndarray, positions: np.ndarray):
        self.time, self.values, self.positions = time, values, positions
        super().__init__(f"non-finite output at t = {time:.9g} s")


class CsvSink:
    """A ``results.csv`` being written: the header, then rows appended in chunks.

    Each chunk goes to the file in one unbuffered write of whole rows, so the file holds
    whole rows only, whatever happens to the process later (a crash, a kill): everything
    written is parseable. When the file system refuses a write (disk full, quota, I/O
    error), what it did not take whole is cut off, the sink takes no more rows, and the
    write raises :class:`RecordingFailed` saying how many rows the file keeps.
    """

    def __init__(self, path, names: Sequence[str]):
        self.path = Path(path)
        self.rows = 0  # whole rows in the file
        self.failure: Optional[str] = None
        self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        # a name with a comma (an FMI 3.0 matrix element, m[1,2]) is quoted
        self._append(",".join(typed_cell(n) if "," in n or '"' in n else n
                              for n in ["time", *names]) + "\n", 0)

    def write(self, rows: np.ndarray, typed_rows: Sequence[list] = ()) -> None:
        """Append ``rows`` (time first, then the values), each followed by its typed values
        (:func:`typed_cell`) if there are any."""
        if not len(rows) or self.failure is not None:
            return
        if not len(typed_rows):
            line = ",".join([TIME_FORMAT] + [CSV_FORMAT] * (rows.shape[1] - 1)) + "\n"
            text = "".join(line % tuple(row) for row in rows.tolist())
        else:
            text = "".join(",".join([TIME_FORMAT % row[0], *(CSV_FORMAT % v for v in row[1:]),
                                     *map(typed_cell, typed)]) + "\n"
                           for row, typed in zip(rows.tolist(), typed_rows))
        self._append(text, len(rows))

    def _append(self, text: str, rows: int) -> None:
        """Append ``text``, which holds ``rows`` rows (0: the header)."""
        data = text.encode("utf-8")
        start = os.lseek(self._fd, 0, os.SEEK_END)
        done = 0
        try:
            while done < len(data):
                done += os.write(self._fd, data[done:])
        except OSError as error:
            whole = data.rfind(b"\n", 0, done) + 1  # the lines that went in whole
            os.ftruncate(self._fd, start + whole)
            if rows:
                self.rows += data.count(b"\n", 0, whole)
            self.failure = (f"writing {self.path} failed ({error.strerror or error}); it "
                            f"keeps the {self.rows} rows written before")
            raise RecordingFailed(self.failure) from None
        self.rows += rows

    def close(self) -> None:
        os.close(self._fd)


class RecordingFailed(OSError):
    """The results file refused a write (see :class:`CsvSink`)."""


def typed_cell(value) -> str:
    """A typed value as a CSV cell: integers as written, booleans 1/0, strings in double
    quotes (a quote doubled), binaries as quoted hexadecimal."""
    if isinstance(value, (bool, np.bool_)):
        return "1" if value else "0"
    if isinstance(value, (bytes, bytearray)):
        value = bytes(value).hex()
    if isinstance(value, str):
        return '"' + value.replace('"', '""') + '"'
    return "" if value is None else str(value)


def _columns(names: Sequence[str], rows: Sequence[list]) -> Dict[str, np.ndarray]:
    """The typed rows as one array per name."""
    columns = list(zip(*rows)) if rows else [()] * len(names)
    return {name: np.array(column) if column and not isinstance(column[0], (str, bytes))
            else np.array(column, dtype=object) for name, column in zip(names, columns)}


class Recorder(Observer):
    """Records selected entries of the master's output vector (the master's first
    observer: the row at ``t = 0`` at the start, then one per base step).

    Parameters
    ----------
    names : sequence of str
        ``component.variable`` name of every entry of the output vector.
    steps : int
        Number of base steps; the rows are those of ``t_n = t_0 + n h``, ``n = 0 .. steps``.
    step : float
        Base communication step ``h`` [s].
    select : sequence of str, optional
        Names to record (default: all).
    every : int, optional
        Record every ``every``-th base step (default 1: all).
    stream_to : path, optional
        Write the rows to this CSV file in chunks instead of keeping them in memory.
    start : float, optional
        The start time ``t0`` [s]: the rows are those of ``t0 + n h``.
    typed : (sequence of str, array), optional
        The names of the master's typed store (integers, booleans, strings, enumerations,
        binaries) and the store itself (read at each recorded step); recorded after the
        real columns.
    """

    def __init__(self, names: Sequence[str], steps: int, step: float,
                 select: Optional[Sequence[str]] = None, every: int = 1,
                 stream_to=None, typed=((), None), start: float = 0.0):
        typed_names, self._store = typed
        position = {name: i for i, name in enumerate(names)}
        typed_position = {name: i for i, name in enumerate(typed_names)}
        chosen = list(names) + list(typed_names) if select is None else list(select)
        missing = [n for n in chosen if n not in position and n not in typed_position]
        if missing:
            raise unknown_name("output", missing[0], [*names, *typed_names])
        self.typed_names = [n for n in chosen if n in typed_position]
        self._typed_index = np.array([typed_position[n] for n in self.typed_names],
                                     dtype=np.intp)
        self._typed_rows: List[list] = []
        chosen = [n for n in chosen if n in position]
        if int(every) != every or every < 1:
            raise ConfigurationError(f"record every = {every} must be an integer >= 1")
        self.names = chosen
        self._index = np.array([position[n] for n in chosen], dtype=np.intp)
        self.step = step
        self.t0 = start
        self.every = int(every)
        self.last = steps  # the last step is recorded also when no every-th one
        self.rows = 0  # base steps offered to the recorder so far
        self._kept = 0  # rows in the buffer
        capacity = steps // self.every + 1 + (steps % self.every > 0)
        if stream_to is None and capacity * (len(chosen) + 1) * 8 > MEMORY_LIMIT_BYTES:
            raise ConfigurationError(
                f"recording {capacity} rows of {len(chosen)} outputs in memory would take "
                f"{capacity * (len(chosen) + 1) * 8 / 2 ** 30:.1f} GiB (more than "
                f"{MEMORY_LIMIT_BYTES / 2 ** 30:g} GiB): record every n-th step, fewer outputs, "
                f"or stream the rows to a CSV file (--record-every on the command line)")
        self._sink = None if stream_to is None else CsvSink(stream_to,
                                                            chosen + self.typed_names)
        if self._sink is not None:
            capacity = min(capacity, CHUNK_ROWS)
        self._buffer = np.empty((capacity, len(chosen) + 1))  # time, then the values
        self._flushed_at = time.perf_counter()
        self._watched: Optional[np.ndarray] = None  # buffer columns checked (watch)
        self._scanned = 0  # rows of the buffer checked so far
        self._flushed = 0  # rows written to the sink so far

    def start(self, execution, y: np.ndarray) -> None:
        self.record(y)

    def record(self, y: np.ndarray) -> None:
        """Offer the row of the next base step (kept if it is an ``every``-th one)."""
        self.end_step(self.rows - 1, y)

    def end_step(self, k: int, y: np.ndarray) -> None:
        n = self.rows
        self.rows += 1
        if n % self.every and n != self.last:
            return
        if self._kept == len(self._buffer):
            self._flush()
        row = self._buffer[self._kept]
        row[0] = self.t0 + n * self.step
        y.take(self._index, out=row[1:], mode="clip")
        if self.typed_names:
            self._typed_rows.append(self._store[self._typed_index].tolist())
        self._kept += 1
        if self._watched is not None and self._kept - self._scanned >= SCAN_ROWS:
            self.scan()
        if self._sink is not None and self._kept % FLUSH_CHECK_ROWS == 0:
            self._flush_if_due()

    def end_steps(self, ys: np.ndarray) -> None:
        """Offer the rows of consecutive base steps at once, ``ys[i]`` the output vector
        after each: what :meth:`end_step` does for each of them (without typed values: the
        compiled loop, which calls this, moves none)."""
        n = self.rows + np.arange(len(ys))
        self.rows += len(ys)
        kept = np.nonzero((n % self.every == 0) | (n == self.last))[0]
        while len(kept):
            if self._kept == len(self._buffer):
                self._flush()
            count = min(len(kept), len(self._buffer) - self._kept)
            block = self._buffer[self._kept:self._kept + count]
            block[:, 0] = self.t0 + n[kept[:count]] * self.step
            block[:, 1:] = ys[np.ix_(kept[:count], self._index)]
            self._kept += count
            kept = kept[count:]
            if self._watched is not None and self._kept - self._scanned >= SCAN_ROWS:
                self.scan()
        if self._sink is not None:
            self._flush_if_due()

    def watch(self, positions: Sequence[int]) -> bool:
        """Check the outputs at ``positions`` of the output vector for finite values in
        every row (:meth:`scan`, every :data:`SCAN_ROWS` rows): possible, and then done,
        only when every row is recorded with all of them (``every == 1``); returns
        whether it is. A master that lets its recorder watch need not check each step."""
        column = {int(p): j for j, p in enumerate(self._index)}
        if self.every != 1 or any(int(p) not in column for p in positions):
            return False
        self._watched = np.array([column[int(p)] + 1 for p in positions], dtype=np.intp)
        return True

    def scan(self) -> None:
        """Check the rows recorded since the last scan; at the first with a NaN or an
        infinity among the watched columns, drop it and every row after it and raise
        :class:`NonFiniteRow`."""
        if self._watched is None or self._scanned == self._kept:
            return
        block = self._buffer[self._scanned:self._kept][:, self._watched]
        bad = ~np.isfinite(block).all(axis=1)
        if bad.any():
            first = self._scanned + int(np.argmax(bad))
            row = self._buffer[first].copy()
            self._kept = self._scanned = first
            del self._typed_rows[first:]
            self.rows = self._flushed + first
            raise NonFiniteRow(float(row[0]), row[1:], self._index)
        self._scanned = self._kept

    def _flush_if_due(self) -> None:
        if time.perf_counter() - self._flushed_at >= FLUSH_SECONDS:
            self._flush()

    def _flush(self) -> None:
        self._flushed_at = time.perf_counter()
        self.scan()
        self._sink.write(self._buffer[:self._kept], self._typed_rows)
        self._flushed += self._kept
        self._kept = self._scanned = 0
        self._typed_rows = []

    def result(self) -> "Results":
        """The recorded rows (read back from the file when streaming), without a
        non-finite row a watching master did not take up (and the rows after it)."""
        try:
            self.scan()
        except NonFiniteRow:
            pass
        if self._sink is None:
            rows = self._buffer[:self._kept]
            return Results(rows[:, 0].copy(), list(self.names), rows[:, 1:],
                           typed=_columns(self.typed_names, self._typed_rows))
        self._flush()
        self._sink.close()
        return read_csv(self._sink.path)


def write_csv(results: "Results", path) -> Path:
    """Write ``results`` as ``results.csv``: a header ``time,<names>``, one row per
    recorded step, the time as the shortest text that reads back exactly, the values with
    17 significant digits; the typed columns after the real ones."""
    sink = CsvSink(path, [*results.names, *results.typed])
    try:
        sink.write(np.column_stack([results.time, results.data]),
                   list(zip(*results.typed.values())) if results.typed else ())
    finally:
        sink.close()
    return sink.path


def read_csv(path) -> "Results":
    """Read a ``results.csv`` written by :func:`write_csv` or a streaming recorder: the
    numeric columns as reals, the others (strings, binaries) as typed columns."""
    path = Path(path)
    with path.open(newline="") as handle:
        names = next(csv.reader(handle))
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError:
        return _read_typed_csv(path)
    if data.size == 0:
        data = np.zeros((0, len(names)))
    return Results(data[:, 0], names[1:], data[:, 1:])


def _read_typed_csv(path: Path) -> "Results":
    with path.open(newline="") as handle:
        reader = csv.reader(handle)
        header = next(reader)
        rows = list(reader)
    columns = list(zip(*rows)) if rows else [()] * len(header)
    numeric, typed = {}, {}
    for name, column in zip(header, columns):
        try:
            numeric[name] = np.array([float(v) for v in column])
        except ValueError:
            typed[name] = np.array(column, dtype=object)
    names = [n for n in header[1:] if n in numeric]
    data = np.column_stack([numeric[n] for n in names]) if names else np.zeros((len(rows), 0))
    return Results(numeric["time"], names, data, typed=typed)


@dataclass
class Results:
    """Recorded time series: ``time[i]`` and ``data[i, j]`` for ``names[j]``."""

    time: np.ndarray
    names: List[str]
    data: np.ndarray
    info: Dict[str, object] = field(default_factory=dict)
    #: The typed columns (integers, booleans, strings, enumerations, binaries) by name.
    typed: Dict[str, np.ndarray] = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        if name in self.typed:
            return self.typed[name]
        try:
            return self.data[:, self.names.index(name)]
        except ValueError:
            raise unknown_name("recorded variable", name, [*self.names, *self.typed]) from None

    def vector(self, name: str, size: int) -> np.ndarray:
        """``name[1..size]`` as an array of shape (rows, size)."""
        return np.column_stack([self[f"{name}[{i}]"] for i in range(1, size + 1)])

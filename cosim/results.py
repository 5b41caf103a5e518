"""Results: record signals during a run, stream them to HDF5, load them back (also partial).

Layout of ``results.h5``::

    /time                       communication instants [s]
    /signals/<component>/<var>  one dataset per recorded output, attrs unit, type (real, integer,
                                boolean, enumeration, string; strings stored as UTF-8 text)
    /extra/<component>/<key>    arrays a component offers through ``extra_results()``
    attrs: scenario (resolved YAML), versions (JSON), seed, master, pruned, rows,
           complete (bool), error (str); at the end wall_time_s, device_time_s, master_stats

:class:`ResultsStream` creates the file before the simulation (``complete = False``) and
appends the recorded rows to chunked, resizable datasets about once a second of wall time
(or, when a flush is slow, every ``FLUSH_COST`` ^-1 = 20 flush durations: a flush writes every
dataset, ~0.1 s for the main job's 38 under load, which at 1 s was 12 % of a Gauss-Seidel run),
each time followed by an HDF5 flush.  Between flushes the library does not touch the file,
so a process killed there leaves the file as it was after the last flush: at most the last
interval is lost.  ``rows`` is set and flushed after the data are flushed; :func:`load_results`
reads the first ``rows`` rows (or, for a file cut inside a flush, the common length).  The
streamed datasets are not compressed, so rewriting a partly filled chunk never moves it.
A disk about to fill (or a failing write) raises :class:`ResultsWriteError` once; the stream
then stops writing, and what the last flush put on disk stays readable.
"""
from __future__ import annotations

import json
import platform
import shutil
import sys
import time
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from .fmi_types import STRINGS
from .system import System

_PACKAGES = ("numpy", "scipy", "pandas", "h5py", "pydantic", "fmpy", "pythonfmu", "casadi", "scikit-fem",
             "scikit-image", "cellstretcher-cosim")


def package_versions() -> dict[str, str]:
    versions = {"python": platform.python_version(), "machine": platform.machine(),
                "platform": platform.platform()}
    for pkg in _PACKAGES:
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            pass
    return versions


class Recorder:
    """Keeps the requested outputs at every ``every``-th communication point.

    Each kept row also goes to ``sink.append(t, row)`` (a :class:`ResultsStream`) if given;
    ``finish()`` hands it the last instant reached when that was not a kept one.  A ``progress``
    (:class:`cosim.progress.Progress`, device seconds) is shown the instant reached every
    1/``PROGRESS_UPDATES`` of its total and at ``finish()``: the bar redraws at most every 0.1 s
    and the log prints tenths, so an update per row would only cost a call per event.
    """

    PROGRESS_UPDATES = 200

    def __init__(self, system: System, refs: list[str], every: int = 1, sink=None):
        self.refs = list(refs)
        self.every, self.sink = every, sink
        self.system = system
        self._index = np.array([system.output_index(*ref.split(".", 1)) for ref in self.refs], dtype=int)
        declared = {ref: system.components[ref.split(".")[0]].variable(ref.split(".", 1)[1]) for ref in self.refs}
        self.units = {ref: v.unit for ref, v in declared.items()}
        self.types = {ref: v.type for ref, v in declared.items()}
        self._times: list[float] = []
        self._rows: list[np.ndarray] = []
        self._count = 0
        self._last = None
        self._sunk = None          # the last instant handed to the sink
        self.progress = None
        self._shown_at = -np.inf   # the next instant at which ``progress`` is updated

    def __call__(self, t: float, outputs: np.ndarray | None = None) -> None:
        """Keep the row at t; ``outputs``: ``system.output_vector()`` at t if already taken (the
        master's checks took it: ``Master.checked_outputs``)."""
        row = (self.system.output_vector() if outputs is None else outputs)[self._index]
        self._last = (t, row)
        if self._count % self.every == 0:
            self._times.append(t)
            self._rows.append(row)
            if self.sink is not None:
                self.sink.append(t, row)
                self._sunk = t
        self._count += 1
        if t >= self._shown_at and self.progress is not None:
            self.progress.update(t)
            self._shown_at = t + self.progress.total / self.PROGRESS_UPDATES

    def finish(self) -> None:
        """Show ``progress`` the last instant reached, and hand the sink that instant if it does
        not have it (also after an interruption between two of the lines above), so the file ends
        where ``arrays`` does."""
        last = self._last
        if last is not None and self.progress is not None:
            self.progress.update(last[0])
        if last is not None and self.sink is not None and self._sunk != last[0]:
            self.sink.append(*last)
            self._sunk = last[0]

    def arrays(self) -> dict[str, np.ndarray]:
        """``{"time": t, "comp.var": values}``, always ending at the last instant reached."""
        times, rows = list(self._times), list(self._rows)
        if self._last is not None and (not times or times[-1] != self._last[0]):
            times.append(self._last[0])
            rows.append(self._last[1])
        data = np.array(rows) if rows else np.zeros((0, len(self.refs)))
        out = {"time": np.array(times)}
        for k, ref in enumerate(self.refs):
            out[ref] = data[:, k] if len(data) else np.zeros(0)
            if self.types[ref] == "string":  # interned ids -> text
                out[ref] = np.array([STRINGS.lookup(v) for v in out[ref]], dtype=object)
        return out


class ResultsWriteError(OSError):
    """Writing results.h5 failed (full disk, I/O error); the message is one line."""


# Files whose HDF5 library state is broken by a failed write: closing (or garbage-collecting)
# them after an out-of-space error crashes h5py (segfault), so they are kept open until the
# process ends with os._exit (see cosim.cli.main).
BROKEN_FILES: list = []


def _from_h5py_dealloc(tb) -> bool:
    return tb is not None and "_objects" in tb.tb_frame.f_code.co_filename and "h5py" in tb.tb_frame.f_code.co_filename


def _silence_h5py_dealloc_reports() -> None:
    """After a failed write h5py reports every object of the broken file it frees (a
    traceback through sys.excepthook and an "Exception ignored" through sys.unraisablehook,
    each); drop those two kinds of report, pass every other on."""
    if getattr(sys.excepthook, "_cosim", False):
        return
    previous_except, previous_unraisable = sys.excepthook, sys.unraisablehook

    def excepthook(kind, value, tb):
        if not _from_h5py_dealloc(tb):
            previous_except(kind, value, tb)

    def unraisablehook(info):
        if "h5py" not in repr(info.object):
            previous_unraisable(info)

    excepthook._cosim = True
    sys.excepthook, sys.unraisablehook = excepthook, unraisablehook


def _attr(value):
    return json.dumps(value) if isinstance(value, (dict, list)) else ("" if value is None else value)


_H5_DTYPE = {"integer": np.int64, "enumeration": np.int64, "boolean": bool, "string": h5py.string_dtype()}


def _typed_column(values: np.ndarray, kind: str) -> np.ndarray:
    """A recorded float column in its declared type (strings are interned ids)."""
    if kind == "string":
        return np.array([STRINGS.lookup(v) for v in values], dtype=object)
    return values.astype(_H5_DTYPE.get(kind, float))


class ResultsStream:
    """``results.h5`` written during the run: ``append`` rows, ``close`` with the final attrs.

    Before every flush the free space of the file system is checked: with less than
    ``FREE_MARGIN`` plus four times the bytes to write, the stream stops cleanly (the file is
    closed with what it has, still readable) instead of letting HDF5 run into ENOSPC, after
    which the library cannot even close the file.
    """

    CHUNK = 1024
    FREE_MARGIN = 1 << 20
    FLUSH_INTERVAL = 1.0
    FLUSH_COST = 0.05        # at most this share of the wall time spent in flushes

    def __init__(self, path: Path, refs: list[str], units: dict[str, str], attrs: dict,
                 types: dict[str, str] | None = None):
        self.path, self.refs = Path(path), list(refs)
        self.types = [(types or {}).get(ref, "real") for ref in self.refs]
        self.failed: str | None = None
        self._times: list[float] = []
        self._rows: list[np.ndarray] = []
        self._written, self._t_on_disk = 0, None
        self._last_flush = time.monotonic()
        self._interval = self.FLUSH_INTERVAL
        self._file = None
        _silence_h5py_dealloc_reports()
        self._check_room(0)
        try:
            self._file = h5py.File(self.path, "w")
            opts = dict(shape=(0,), maxshape=(None,), chunks=(self.CHUNK,), dtype=float)
            self._time = self._file.create_dataset("time", **opts)
            self._datasets = []
            for ref, kind in zip(self.refs, self.types):
                comp, var = ref.split(".", 1)
                ds = self._file.create_dataset(f"signals/{comp}/{var}",
                                               **{**opts, "dtype": _H5_DTYPE.get(kind, float)})
                ds.attrs["unit"] = units.get(ref, "")
                ds.attrs["type"] = kind
                self._datasets.append(ds)
            for key, value in {**attrs, "complete": False, "rows": 0}.items():
                self._file.attrs[key] = _attr(value)
            self._file.flush()
        except (OSError, RuntimeError) as exc:
            self._broken(exc)

    def append(self, t: float, row: np.ndarray) -> None:
        if self.failed:
            return
        self._times.append(t)
        self._rows.append(row)
        if time.monotonic() - self._last_flush >= self._interval:
            self.flush()

    def flush(self) -> None:
        """Write the buffered rows and flush; safe to repeat after an interruption inside it.

        With too little room for the whole buffer, the rows that fit are written first, then the
        stream stops (a batch grows with the flush interval, so a loaded machine must not lose
        more of the run than an idle one)."""
        if self.failed or not self._times:
            return
        start = time.monotonic()
        row_bytes = 8 * (len(self.refs) + 1)
        fit = self._rows_that_fit(row_bytes)
        if fit < len(self._times):
            if fit:
                self._write(fit)
            self._check_room(row_bytes * len(self._times))
        self._write(len(self._times))
        self._last_flush = time.monotonic()
        self._interval = max(self.FLUSH_INTERVAL, (self._last_flush - start) / self.FLUSH_COST)

    def _write(self, count: int) -> None:
        """Append the first ``count`` buffered rows to the datasets and flush the file."""
        n = self._written + count
        data = np.array(self._rows[:count]).reshape(count, len(self.refs))
        try:
            columns = [_typed_column(c, kind) for c, kind in zip(data.T, self.types)]
            for ds, column in zip([self._time, *self._datasets], [np.asarray(self._times[:count]), *columns]):
                if ds.shape[0] != n:
                    ds.resize((n,))
                ds[self._written:n] = column
            self._file.flush()
            self._file.attrs["rows"] = n  # only once the rows are on disk
            self._file.flush()
        except (OSError, RuntimeError) as exc:
            self._broken(exc)
        self._written, self._t_on_disk = n, self._times[count - 1]
        del self._times[:count], self._rows[:count]

    def _rows_that_fit(self, row_bytes: int) -> int:
        """Buffered rows that can be written keeping ``FREE_MARGIN`` plus four times their size free."""
        free = shutil.disk_usage(self.path.parent).free
        return int(min(len(self._times), max(0, free - self.FREE_MARGIN) // (4 * row_bytes)))

    def _kept(self) -> str:
        return "nothing kept" if self._t_on_disk is None else \
            f"the data up to t = {self._t_on_disk:.6g} s is kept in {self.path}"

    def _check_room(self, nbytes: int) -> None:
        free = shutil.disk_usage(self.path.parent).free
        if free >= self.FREE_MARGIN + 4 * nbytes:
            return
        need = f"{(self.FREE_MARGIN + 4 * nbytes) / 1e6:.3g} MB needed"
        self.failed = f"disk full: {free / 1e6:.3g} MB free on {self.path.parent}, {need}" + \
            (f"; {self._kept()}" if self._file is not None else "")
        if self._file is not None:
            try:
                self._file.attrs["error"] = "disk full"
                self._file.close()
            except (OSError, RuntimeError):
                BROKEN_FILES.append(self._file)
        raise ResultsWriteError(self.failed)

    def _broken(self, exc: Exception) -> None:
        BROKEN_FILES.append(self._file)
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        self.failed = f"cannot write {self.path} ({first[:200]}); {self._kept()}"
        raise ResultsWriteError(self.failed)

    def close(self, attrs: dict, extra: dict[str, dict[str, np.ndarray]] | None = None) -> None:
        """Flush the rest, add ``extra`` arrays and final ``attrs`` (e.g. ``complete``), close."""
        self.flush()
        if self.failed:
            return
        nbytes = sum(np.asarray(v).nbytes for items in (extra or {}).values() for v in items.values())
        self._check_room(nbytes)
        try:
            for comp, items in (extra or {}).items():
                for key, value in items.items():
                    self._file.create_dataset(f"extra/{comp}/{key}", data=np.asarray(value), compression="gzip")
            for key, value in attrs.items():
                self._file.attrs[key] = _attr(value)
            self._file.close()
        except (OSError, RuntimeError) as exc:
            self._broken(exc)


@dataclass
class RunResults:
    """A loaded run: ``frame`` (time-indexed DataFrame, columns ``comp.var``), units, attrs."""

    frame: pd.DataFrame
    units: dict[str, str]
    attrs: dict

    def component(self, name: str) -> pd.DataFrame:
        cols = [c for c in self.frame.columns if c.split(".", 1)[0] == name]
        return self.frame[cols].rename(columns=lambda c: c.split(".", 1)[1])

    @property
    def components(self) -> list[str]:
        return sorted({c.split(".", 1)[0] for c in self.frame.columns})


def load_results(path: str | Path) -> RunResults:
    """Load ``results.h5`` into a DataFrame indexed by time; a partial file (a run killed or
    still running, ``complete`` false) gives the rows its last flush wrote."""
    with h5py.File(path, "r", locking=False) as f:
        columns, units = {"time": f["time"]}, {}
        for comp in f.get("signals", {}):
            for var in f["signals"][comp]:
                columns[f"{comp}.{var}"] = f["signals"][comp][var]
                units[f"{comp}.{var}"] = columns[f"{comp}.{var}"].attrs.get("unit", "")
        n = min(ds.shape[0] for ds in columns.values())
        if "rows" in f.attrs:
            n = min(n, int(f.attrs["rows"]))
        data = {ref: (ds.asstr()[:n] if ds.attrs.get("type") == "string" else ds[:n])
                for ref, ds in columns.items()}
        attrs = {}
        for k, v in f.attrs.items():
            if isinstance(v, str) and v[:1] in "[{":
                try:
                    v = json.loads(v)
                except json.JSONDecodeError:
                    pass
            attrs[k] = v.item() if isinstance(v, np.generic) else v
    t = data.pop("time")
    return RunResults(pd.DataFrame(data, index=pd.Index(t, name="time")), units, attrs)


def load_extra(path: str | Path, component: str, key: str) -> np.ndarray:
    with h5py.File(path, "r", locking=False) as f:
        return f[f"extra/{component}/{key}"][()]

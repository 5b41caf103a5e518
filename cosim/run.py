"""Run a scenario: build the (pruned) system, pick the master, record, summarise, write."""
from __future__ import annotations

import contextlib
import json
import os
import signal
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.integrate import trapezoid
import yaml

from .component import ComponentError
from .masters import MASTERS
from .progress import Progress
from .registry import ImportRefused, import_object
from .results import Recorder, ResultsStream, ResultsWriteError, load_results, package_versions
from .run_folder import RunFolder, RunFolderError
from .scenario import REDUCTIONS, ScenarioError, ScenarioSpec, build_system
from .time_checks import TimeError, check_sampling


@dataclass
class RunOutcome:
    summary: dict
    arrays: dict[str, np.ndarray]
    units: dict[str, str]
    stats: dict
    complete: bool
    error: str | None = None
    pruned: list[str] = field(default_factory=list)
    results_path: Path | None = None
    types: dict[str, str] = field(default_factory=dict)


def make_master(spec: ScenarioSpec, system):
    m = spec.master
    cls = MASTERS[m.type]
    try:
        return cls(system, m.step, m.extrapolation, **m.master_options())
    except TypeError as exc:
        raise ScenarioError("master", m.type, f"option not accepted by this master ({exc})") from None
    except (ValueError, ComponentError) as exc:
        raise ScenarioError("master", m.type, str(exc)) from None


def time_mean(t: np.ndarray, v: np.ndarray) -> float:
    """Time average of a recorded signal (trapezoid).  A record is per master step or event,
    so its samples are not evenly spaced and cluster at events (frames, DAC latches, pump
    micro-steps): a plain sample mean would weight those instants."""
    if len(v) < 2 or t[-1] <= t[0]:
        return float(np.mean(v))
    return float(trapezoid(v, t) / (t[-1] - t[0]))


def _reduce(t: np.ndarray, values: np.ndarray, how: str) -> float:
    if len(values) == 0:
        return float("nan")
    return float({"final": lambda v: v[-1], "initial": lambda v: v[0], "max": np.max, "min": np.min,
                  "mean": lambda v: time_mean(t, v), "rms": lambda v: np.sqrt(time_mean(t, v ** 2))}[how](values))


def _load_callable(ref: str, path: str):
    try:
        fn = import_object(ref)
    except ImportRefused as exc:
        raise ScenarioError(path, ref, str(exc)) from None
    if not callable(fn):
        raise ScenarioError(path, ref, "is not callable")
    return fn


def summarise(spec: ScenarioSpec, raw: dict, arrays: dict) -> dict:
    summary = {}
    for key, item in spec.summary.items():
        if key == "hook":
            summary.update(_load_callable(item, "summary.hook")(arrays, raw))
            continue
        if not isinstance(item, dict) or "of" not in item:
            raise ScenarioError(f"summary.{key}", item, "expected {of: component.output, reduce: final|max|min|mean|rms}")
        how = item.get("reduce", "final")
        if how not in REDUCTIONS:
            raise ScenarioError(f"summary.{key}.reduce", how, f"must be one of {', '.join(REDUCTIONS)}")
        if item["of"] not in arrays:
            raise ScenarioError(f"summary.{key}.of", item["of"], "is not a recorded output")
        summary[key] = _reduce(arrays["time"], arrays[item["of"]], how)
    return summary


def validate_summary(spec: ScenarioSpec, refs: list[str]) -> None:
    """Check the summary entries before running, so bad input never costs a run."""
    for key, item in spec.summary.items():
        if key == "hook":
            _load_callable(item, "summary.hook")
        elif not isinstance(item, dict) or "of" not in item:
            raise ScenarioError(f"summary.{key}", item, "expected {of: component.output, reduce: ...}")
        elif item["of"] not in refs:
            raise ScenarioError(f"summary.{key}.of", item["of"], "is not among the recorded outputs")
        elif item.get("reduce", "final") not in REDUCTIONS:
            raise ScenarioError(f"summary.{key}.reduce", item.get("reduce"), f"must be one of {', '.join(REDUCTIONS)}")
    if spec.report:
        _load_callable(spec.report, "report")


def prepare(spec: ScenarioSpec):
    """Build everything a run needs; raises ScenarioError on bad input (nothing written)."""
    system, refs, pruned = build_system(spec)
    validate_summary(spec, refs)
    try:
        check_sampling(spec.master, system)
    except TimeError as exc:
        raise ScenarioError(exc.path, exc.value, exc.message) from None
    master = make_master(spec, system)
    return system, refs, pruned, master


@contextlib.contextmanager
def deferred_interrupts():
    """Hold Ctrl-C (SIGINT) back while the run is being written; yields the list of those caught.

    A second Ctrl-C while an interrupted run writes its results would otherwise lose them.
    Only the main thread can install signal handlers; elsewhere this does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield []
        return
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield caught
    finally:
        signal.signal(signal.SIGINT, previous)


def run_scenario(spec: ScenarioSpec, raw: dict, out_dir: str | Path | None = None,
                 progress: bool = True, plots: bool = True) -> RunOutcome:
    """Run the scenario; with ``out_dir``, stream results.h5 and write summary.json and plots
    into a fresh run folder that replaces ``out_dir`` at the end (:mod:`cosim.run_folder`)."""
    system, refs, pruned, master = prepare(spec)
    recorder = Recorder(system, refs, spec.record_every)
    with contextlib.ExitStack() as stack:
        folder = None
        if out_dir is not None:
            folder = stack.enter_context(RunFolder(out_dir))
            try:
                recorder.sink = ResultsStream(folder.path / "results.h5", refs, recorder.units,
                                              _start_attrs(spec, raw, pruned), types=recorder.types)
            except ResultsWriteError as exc:
                folder.discard()
                raise RunFolderError(f"--out = '{out_dir}': {exc}") from None
        complete, error, wall = _simulate(spec, master, recorder, progress)
        with deferred_interrupts():
            outcome = _outcome(spec, raw, recorder, master, pruned, complete, error, wall)
            if folder is not None:
                _finish(folder, spec, outcome, system, recorder.sink, plots)
    return outcome


def _simulate(spec, master, recorder, progress) -> tuple[bool, str | None, float]:
    """Run the master, recording every step; (complete, error, wall time)."""
    recorder.progress = bar = Progress(spec.duration, spec.name, enabled=progress)
    complete, error = True, None
    start = time.perf_counter()
    try:
        try:
            master.run(spec.duration, record=recorder)   # every row from the outputs the master's checks took
        except KeyboardInterrupt:
            complete, error = False, "interrupted by the user"
        except (ComponentError, ResultsWriteError) as exc:
            complete, error = False, str(exc)
        try:
            recorder.finish()        # after an interruption too: the file ends where the arrays do
        except ResultsWriteError as exc:
            complete, error = False, str(exc)
    finally:
        bar.close()
    return complete, error, time.perf_counter() - start


def _outcome(spec, raw, recorder, master, pruned, complete, error, wall) -> RunOutcome:
    arrays = recorder.arrays()
    device_time = float(arrays["time"][-1]) if len(arrays["time"]) else 0.0
    summary = {"complete": complete}
    if error:
        summary["error"] = error
    if master.stats.terminated:
        summary["terminated"] = master.stats.terminated
    if complete or len(arrays["time"]) > 1:
        try:
            summary.update(summarise(spec, raw, arrays))
        except Exception as exc:  # a summary of a partial run may fail; keep the run
            if complete:
                raise
            summary["summary_error"] = str(exc)
    summary.update(device_time_s=device_time, wall_time_s=wall)
    return RunOutcome(summary, arrays, recorder.units, master.stats.as_dict(), complete, error, pruned,
                      types=recorder.types)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


def _write_text(path: Path, text: str) -> None:
    """Write whole or not at all (a full disk must not leave half a summary.json)."""
    tmp = path.with_name(path.name + ".part")
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _start_attrs(spec, raw, pruned) -> dict:
    return {"scenario": yaml.safe_dump(raw, sort_keys=False), "versions": package_versions(),
            "seed": spec.seed, "master": spec.master.type, "pruned": pruned, "error": ""}


def _finish(folder: RunFolder, spec, outcome: RunOutcome, system, stream: ResultsStream, plots: bool) -> None:
    """Close results.h5, write summary.json and plots, move the run folder into place.

    A write that fails (full disk) leaves the run folder where it is (``<out>.partial``) with
    what could be written, marks the outcome incomplete and names the folder in the error.
    """
    extra = {}
    for name, comp in system.components.items():
        getter = getattr(comp, "extra_results", None)
        items = getter() if callable(getter) else None
        if items:
            extra[name] = items
    summary_path = folder.path / "summary.json"
    try:
        stream.close({"wall_time_s": outcome.summary["wall_time_s"], "device_time_s": outcome.summary["device_time_s"],
                      "master_stats": outcome.stats, "complete": outcome.complete, "error": outcome.error or ""},
                     extra)
    except ResultsWriteError:
        pass
    try:
        if stream.failed:
            outcome.summary.update(complete=False, error=stream.failed)
        _write_text(summary_path, json.dumps(_jsonable(outcome.summary), indent=2) + "\n")
        if stream.failed:
            raise ResultsWriteError(stream.failed)
        if plots:
            from .plotting import plot_components
            plot_components(load_results(stream.path), folder.path / "plots")
            if spec.report:
                _load_callable(spec.report, "report")(outcome.arrays, outcome.summary, folder.path / "plots")
        folder.commit()
    except OSError as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        outcome.complete = False
        outcome.error = stream.failed or f"{message}; the data written so far is in {folder.path}"
        outcome.results_path = folder.path / "results.h5"
        return
    outcome.results_path = folder.out / "results.h5"

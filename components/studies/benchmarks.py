"""``cosim bench [--quick] [--out DIR]``: work-precision benchmarks of the masters (issue 10).

Cases
-----
* ``fluidic_valve`` (scenarios/bench_fluidic_valve.yaml): pumps + ChipNetwork + two
  MembraneValves under open-loop commands (one valve driven onto its leak gap).  Reference:
  the fair monolithic master (one Radau solve per event interval, rtol 1e-8 on every state
  scaled by its nominal), i.e. no coupling error.
* ``hold_and_ramp`` (the whole device, ideal camera, reduced cell, shortened to fill +
  inject + capture).  The reference is Gauss-Seidel at a macro step 10x below the smallest
  benchmarked one (the masters converge with order 1, so its error is ~10x below the finest
  run's; stated in the output).  (Since transport and cell have continuous forms, the
  monolithic master could run it too, camera and controller being discrete; not yet the
  reference of this case.  The real-time rows use the hybrid master at 1e-6, HR_REFERENCE.)

Every master (jacobi, gauss_seidel, multirate, adaptive, hybrid) runs over a range of macro
steps (adaptive, hybrid: of tolerances).  Error norm, per signal s: e_s = max_t |y_s(t) - y_ref,s(t)| /
max_t |y_ref,s(t)|, with the run linearly interpolated onto the reference's time grid; the
run's error is max_s e_s (the per-signal errors are in the CSV).  Wall time is that of
``run_scenario`` (master + recording), in the same process, one run after the other.

Comparisons at equal error, in the same invocation: each master's wall time at ``--target``
relative error (default 1e-3, log-log interpolation along its curve) over the fastest
master's; never against the reference's own time.  Real-time factors of hold_and_ramp
(ideal and rendered camera) for Gauss-Seidel 1 ms and the hybrid master; native against FMU components (fmus.overhead twins, per do_step);
the render camera against the ideal one (whole hold_and_ramp run); the reduced against the
full cell model for one strain-rate step transient; the main job with the full FSI cell
against the reduced one (CPU time); pruning (outputs that need only the
fluidics, or only the final D) against the whole open-loop device.

Output in ``--out`` (default results/bench), and nothing outside it: bench.json (per case
and master: setting, wall_s, error, steps, rejected; realtime factors), bench.csv, BENCH.md,
work_precision.png, and the FMUs the overhead measurement builds (``fmus/``).  Machines are
shared: compare ratios measured in one run, not seconds.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SCEN = ROOT / "scenarios"
MASTERS = ("jacobi", "gauss_seidel", "multirate", "adaptive", "hybrid", "hybrid_cvodes")
TOLERANCE_MASTERS = ("adaptive", "hybrid", "hybrid_cvodes")
# The adaptive master (step doubling of Gauss-Seidel, order 1) needs steps ~ 1 / tol: on
# bench_fluidic_valve 50 ms took 73 s at 1e-2 and 140 s at 1e-3 (load ~5); below 1e-3 a
# case would take hours, so it runs at the case's tolerances >= this one only.
ADAPTIVE_MIN_TOLERANCE = 1e-3

FLUIDIC_SIGNALS = ["chip.p_inlet", "chip.p_centre", "chip.p_valve_left", "chip.p_valve_right",
                   "valve_left.gap", "valve_right.gap"]
HR_SIGNALS = ["chip.p_inlet", "chip.p_valve_left", "valve_left.gap", "valve_right.gap",
              "transport.x", "transport.y", "cell.D"]
HR_HYBRID_STEP = 50e-3  # hold_and_ramp.yaml's: transport and cell co-integrated, the master steps at events (<= 50 ms)
HR_COSIM_PARTS = "[transport, cell]"   # co-simulated by the work-precision CVODES rows of hold_and_ramp (as measured in session 4)
HR_FAST = ["components.camera.parameters.fidelity=ideal", "components.cell.type=components.cell.reduced:ReducedCell"]


def machine_info() -> dict:
    cpu = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        load = "%.2f %.2f %.2f" % os.getloadavg()
    except OSError:
        load = "?"
    import numpy
    import scipy
    return {"platform": platform.platform(), "cpu": cpu, "cores": os.cpu_count(), "load_average": load,
            "python": platform.python_version(), "numpy": numpy.__version__, "scipy": scipy.__version__,
            "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS", "unset")}


def run(scenario: Path, overrides: list[str]):
    """(wall time s, arrays, error message or None) of one run, nothing written."""
    from cosim.run import run_scenario
    from cosim.scenario import read_scenario
    spec, raw = read_scenario(scenario, overrides)
    t0 = time.perf_counter()
    out = run_scenario(spec, raw, progress=False, plots=False)
    return time.perf_counter() - t0, out.arrays, (None if out.complete else out.error), out


def errors(arrays: dict, ref: dict, signals: list[str]) -> dict[str, float]:
    """Per signal: max over the reference grid of |y - y_ref| / max |y_ref| (see module doc)."""
    t_ref, t = ref["time"], arrays["time"]
    out = {}
    for s in signals:
        yr = np.asarray(ref[s], float)
        if len(t) < 2 or t[-1] < t_ref[-1] * (1 - 1e-9):
            out[s] = math.inf
            continue
        y = np.interp(t_ref, t, np.asarray(arrays[s], float))
        scale = float(np.max(np.abs(yr))) or 1.0
        out[s] = float(np.max(np.abs(y - yr))) / scale
    return out


def master_override(kind: str, value: float, rates: dict | None, hybrid_step: float = 1e-3,
                    cvodes_co_simulate: str | None = None) -> str:
    if kind == "hybrid_cvodes" and cvodes_co_simulate:   # the transport's phase changes are state events
        return "master={type: hybrid, step: 2e-3 s, tolerance: %g, method: CVODES, co_simulate: %s}" % (
            value, cvodes_co_simulate)
    if kind in ("hybrid", "hybrid_cvodes"):
        method = ", method: CVODES" if kind == "hybrid_cvodes" else ""
        return "master={type: hybrid, step: %r s, tolerance: %g%s}" % (hybrid_step, value, method)
    if kind == "adaptive":
        return ("master={type: adaptive, step: 1 ms, tolerance: %g, base: gauss_seidel, control: global, "
                "min_step: 1e-7 s}" % value)
    if kind == "multirate":
        r = ", ".join(f"{k}: {v}" for k, v in (rates or {}).items())
        return "master={type: multirate, step: %r s, rates: {%s}}" % (value, r)
    return "master={type: %s, step: %r s}" % (kind, value)


def equal_error_time(rows: list[dict], target: float):
    """Wall time at ``target`` error, log-log interpolated along the curve; (time, note)."""
    pts = sorted((r["error"], r["wall_s"]) for r in rows if math.isfinite(r["error"]) and r["error"] > 0)
    if not pts:
        return math.nan, "no finite result"
    for (e1, w1), (e2, w2) in zip(pts, pts[1:]):
        if e1 <= target <= e2:
            if e2 == e1:
                return min(w1, w2), ""
            f = (math.log(target) - math.log(e1)) / (math.log(e2) - math.log(e1))
            return math.exp(math.log(w1) + f * (math.log(w2) - math.log(w1))), ""
    if pts[0][0] > target:
        return math.nan, f"error never below {target:g} (best {pts[0][0]:.2g})"
    below = [w for e, w in pts if e <= target]
    return min(below), "upper bound (every run below the target)"


def work_precision(case: str, scenario: Path, base: list[str], signals: list[str], reference: str,
                   steps: list[float], tolerances: list[float], rates: dict, log,
                   hybrid_step: float = 1e-3, cvodes_co_simulate: str | None = None) -> tuple[list[dict], dict]:
    wall_ref, ref, err, out = run(scenario, base + [reference])
    if err:
        raise RuntimeError(f"{case}: reference run failed: {err}")
    log(f"{case}: reference {reference} {wall_ref:.2f} s")
    rows = [{"case": case, "master": "reference", "setting": reference, "wall_s": wall_ref, "error": 0.0,
             "steps": out.stats.get("solver_steps", out.stats["steps"]), "rejected": out.stats["rejected_steps"],
             "status": "ok"}]
    for m in MASTERS:
        values = steps if m not in TOLERANCE_MASTERS else \
            [v for v in tolerances if m != "adaptive" or v >= ADAPTIVE_MIN_TOLERANCE]
        for value in values:
            stats = {}
            try:
                wall, arr, err, out = run(scenario, base + [master_override(m, value, rates, hybrid_step,
                                                                            cvodes_co_simulate)])
                stats = out.stats
                es = errors(arr, ref, signals) if not err else {s: math.inf for s in signals}
            except Exception as exc:  # noqa: BLE001 -- a failing master is a result
                wall, err, es = math.nan, f"{type(exc).__name__}: {exc}", {s: math.inf for s in signals}
            row = {"case": case, "master": m, "setting": value, "wall_s": wall, "error": max(es.values()),
                   "steps": stats.get("solver_steps", stats.get("steps")), "rejected": stats.get("rejected_steps"),
                   "status": "ok" if not err else f"failed: {err}"[:160]}
            row.update({f"e[{s}]": v for s, v in es.items()})
            rows.append(row)
            log(f"{case}: {m} {value:g}: {wall:.2f} s, error {row['error']:.3g} {'' if not err else err[:80]}")
    return rows, {"wall_ref": wall_ref}


def cell_transient(quick: bool) -> dict:
    """Wall time of ReducedCell vs FullCell for a strain-rate step 0 -> 50 1/s."""
    from components.cell.reduced import ReducedCell
    from components.cell.fsi import FullCell
    T, h = (0.03, 0.01) if quick else (0.1, 0.01)
    out = {}
    for name, cls, kw in (("reduced", ReducedCell, {}), ("full", FullCell, {"mode": "transient"})):
        c = cls("cell", **kw)
        c.set_input_vector(np.array([50.0]))
        t0 = time.perf_counter()
        t = 0.0
        while t < T - 1e-12:
            c.do_step(t, h)
            t += h
        out[name] = {"wall_s": time.perf_counter() - t0, "D_final": float(c.y[0])}
    out["ratio_full_over_reduced"] = out["full"]["wall_s"] / out["reduced"]["wall_s"]
    out["setup"] = f"strain-rate step 50 1/s, {T:g} s at {h * 1e3:g} ms steps (FullCell mode transient)"
    return out


# of the real-time rows: transport and cell co-integrated at tolerance 1e-6, recorded every 1 ms (12 s: 0.0135 um RMS
# from the session-6 reference, hybrid 1e-5 with transport and cell co-simulated at 1 ms; i14_s7/cointegrate_ideal.jsonl)
HR_REFERENCE = "master={type: hybrid, step: 1 ms, tolerance: 1e-6, jit: true}"


def trajectory_error(arrays: dict, ref: dict) -> dict:
    """Cell trajectory against the reference: RMS of |(x, y) - (x, y)_ref| (um) at the run's
    recorded instants (its communication points and events; the reference, recorded every
    1 ms, interpolated there) before the earlier end or loss of the two runs.  At the run's
    own instants, so that a run recorded per event (tens of ms apart) is not charged with the
    error of interpolating its own record."""
    t_ref, t = ref["time"], arrays["time"]
    d2 = sum((np.asarray(arrays[s], float) - np.interp(t, t_ref, np.asarray(ref[s], float))) ** 2
             for s in ("transport.x", "transport.y"))
    lost = [np.asarray(a["controller.lost"], float) for a in (arrays, ref)]
    ends = [float(tt[np.argmax(lo > 0)]) if np.any(lo > 0) else float(tt[-1]) for tt, lo in zip((t, t_ref), lost)]
    sel = t < min(ends)
    return {"position_rms_um": float(np.sqrt(np.mean(d2[sel]))) * 1e6}


# the main job's pumps as continuous flow sources (SyringePump ``fidelity: mean``): the same
# device without the stepper's micro-steps (scenarios/results/bench/i14_s13d/README.md)
MEAN_PUMPS = ["components.pump_main.parameters.fidelity=mean", "components.pump_cell.parameters.fidelity=mean"]


def realtime_variants() -> dict[str, list[str]]:
    """The real-time rows: name -> the overrides of hold_and_ramp.yaml (camera and duration apart).
    ``hybrid_mean_pumps`` is the default hybrid master on the device with ``MEAN_PUMPS``: a model
    change, not a master, measured beside it so that its cost and its cell path against the
    (pulse-pump) reference come from the same run."""
    hybrid = "master={type: hybrid, step: %r s, tolerance: 1e-3, jit: true, method: Rodas}" % HR_HYBRID_STEP
    return {"reference": [HR_REFERENCE],
            "gauss_seidel_1ms": ["master={type: gauss_seidel, step: 1 ms}"],
            "hybrid": [hybrid],
            "hybrid_mean_pumps": [hybrid, *MEAN_PUMPS],
            "hybrid_python_step": ["master={type: hybrid, step: %r s, tolerance: 1e-3, jit: true, method: Rodas, "
                                   "compiled_step: false}" % HR_HYBRID_STEP],
            "hybrid_radau": ["master={type: hybrid, step: %r s, tolerance: 1e-3, jit: true}" % HR_HYBRID_STEP],
            "hybrid_cvodes": ["master={type: hybrid, step: %r s, tolerance: 1e-4, jit: true, method: CVODES}"
                              % HR_HYBRID_STEP]}


def realtime(quick: bool, log) -> dict:
    """Real-time factors (device time / wall time of the simulation itself, summary.json's
    ``device_time_s`` / ``wall_time_s``; and per CPU second, the master's ``cpu_time_s``) of
    the whole hold_and_ramp run (its own duration; 4 s with ``quick``), ideal and rendered
    camera, for Gauss-Seidel at 1 ms, the hybrid master
    (compiled, jit; transport and cell co-integrated, steps at events, at most 50 ms apart) as
    the main job runs it (RODAS4 with its compiled C step, issue 14 sessions 8-9), with the same
    RODAS4 step in Python (``compiled_step: false``), with Radau (the session-7 default) and
    with CVODES at tolerance 1e-4 (state events on its output grid, redone by Radau), and the
    default hybrid master on the device with continuous-flow pumps (``realtime_variants``),
    interleaved in this process, each with its cell-trajectory error against HR_REFERENCE.  Every master holds the valve command to the next 1 kHz DAC instant (the
    hybrid master through the valves' ``held_inputs``), so the reference is the same model."""
    dur = ["duration=4 s"] if quick else []        # else the main job's own duration
    masters = realtime_variants()
    out = {"setup": f"hold_and_ramp.yaml, {'4 s' if quick else 'its duration'}, reference {HR_REFERENCE.split('=', 1)[1]}, "
                    f"load {'%.2f %.2f %.2f' % os.getloadavg()} at start"}
    for camera in ("ideal", "render"):
        out[camera] = {}
        ref = None
        for name, master in masters.items():
            _, arr, err, o = run(SCEN / "hold_and_ramp.yaml", [*dur, f"components.camera.parameters.fidelity={camera}", *master])
            s = o.summary
            ref = arr if name == "reference" else ref
            cpu = o.stats.get("cpu_time_s")
            row = {"realtime": s["device_time_s"] / s["wall_time_s"], "wall_s": s["wall_time_s"],
                   "realtime_cpu": s["device_time_s"] / cpu if cpu else None, "cpu_s": cpu,
                   "master_steps": o.stats["steps"], "solver_steps": o.stats.get("solver_steps"),
                   "device_s": s["device_time_s"], "error": err,
                   "capture_time_s": s.get("capture_time_s"), "loss_time_s": s.get("loss_time_s"),
                   "controller_position_rms_um": s.get("position_error_rms_um")}
            if not err and ref is not None and name != "reference":
                row.update(trajectory_error(arr, ref))
                r_sum = out[camera]["reference"]
                for key in ("capture_time_s", "loss_time_s"):
                    a, b = row[key], r_sum[key]
                    row[f"{key[:-2]}_diff_s"] = None if a is None or b is None else a - b
            out[camera][name] = row
            log(f"realtime {camera} {name}: {row}")
    return out


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, np.integer)):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def fsi_main_job(quick: bool) -> dict:
    """Wall and CPU time of the main job with the full FSI cell (hold_and_ramp_fsi.yaml) and
    with the reduced one (hold_and_ramp.yaml), run one after the other."""
    dur = "duration=2 s" if quick else "duration=12 s"
    out = {"setup": f"hold_and_ramp ({dur.split('=')[1]}, Gauss-Seidel 1 ms, render camera): reduced cell "
                    "vs full FSI cell (hold_and_ramp_fsi.yaml: the same job, quasi-steady at the frame instants)"}
    for name, scen in (("reduced", "hold_and_ramp.yaml"), ("full", "hold_and_ramp_fsi.yaml")):
        c0 = time.process_time()
        w, _, err, _ = run(SCEN / scen, [dur])
        out[name] = {"wall_s": w, "cpu_s": time.process_time() - c0, "error": err}
    out["ratio_full_over_reduced"] = out["full"]["cpu_s"] / out["reduced"]["cpu_s"]
    return out


def fmu_overhead(quick: bool, fmu_dir: Path) -> dict:
    try:
        from fmus.overhead import measure
    except ImportError as exc:
        return {"error": f"fmus.overhead not importable: {exc}"}
    try:
        rows = measure(SCEN / "bench_fluidic_valve.yaml",
                       ["duration=0.02 s" if quick else "duration=0.1 s", "master.type=jacobi"], fmu_dir=fmu_dir)
    except Exception as exc:  # noqa: BLE001
        return {"error": f"{type(exc).__name__}: {exc}"}
    nat = sum(r["native_do_step_us"] + r["native_set_inputs_us"] for r in rows.values())
    fmu = sum(r["fmu_do_step_us"] + r["fmu_set_inputs_us"] for r in rows.values())
    return {"rows": rows, "ratio_fmu_over_native": fmu / nat}


def fmu_floor(quick: bool) -> dict:
    """cosim.fmu per set + step + get over bare fmpy calls on a minimal pythonfmu FMU (issue 19)."""
    import tempfile

    from fmus.overhead import build_bare, wrapper_floor
    with tempfile.TemporaryDirectory() as tmp:
        return wrapper_floor(build_bare(tmp), blocks=6 if quick else 20)


def skipping(quick: bool, log) -> list[dict]:
    """Pruning: the open-loop device asked for everything, for the fluidics only, for the final D."""
    from cosim.scenario import build_system, read_scenario
    scen = SCEN / "bench_device_open_loop.yaml"
    dur = "duration=0.2 s" if quick else "duration=0.4 s"
    variants = [("everything (outputs: all)", ["outputs=null"]),
                ("pressures and flows only", ["outputs=[chip.p_inlet, chip.q_outlet_left, chip.q_outlet_right]"]),
                ("final D only", ["outputs=[cell.D]", "summary={D_final: {of: cell.D, reduce: final}}",
                                  f"record_every={10 ** 9}"])]
    rows = []
    for label, ov in variants:
        spec, _ = read_scenario(scen, [dur] + ov)
        system, refs, pruned = build_system(spec)
        wall, arr, err, out = run(scen, [dur] + ov)
        rows.append({"variant": label, "components": sorted(system.components), "pruned": pruned,
                     "recorded": refs, "rows_recorded": len(arr["time"]), "wall_s": wall, "error": err})
        log(f"skipping: {label}: {wall:.2f} s, pruned {pruned}")
    base = rows[0]["wall_s"]
    for r in rows:
        r["speedup"] = base / r["wall_s"]
    return rows


def plot(rows: list[dict], path: Path, target: float) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cases = sorted({r["case"] for r in rows})
    fig, axes = plt.subplots(1, len(cases), figsize=(6 * len(cases), 4.5), squeeze=False)
    for ax, case in zip(axes[0], cases):
        for m in MASTERS:
            pts = sorted((r["error"], r["wall_s"]) for r in rows if r["case"] == case and r["master"] == m
                         and math.isfinite(r["error"]) and r["error"] > 0 and math.isfinite(r["wall_s"]))
            if pts:
                ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=m)
        ref = [r for r in rows if r["case"] == case and r["master"] == "reference"]
        if ref:
            ax.axhline(ref[0]["wall_s"], color="k", ls="--", label=f"reference ({ref[0]['setting'].split(',')[0]})")
        ax.axvline(target, color="grey", ls=":")
        ax.set_xlabel("max relative error (max over signals of max_t |y - y_ref| / max |y_ref|)")
        ax.set_ylabel("wall time [s]")
        ax.set_title(case)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def markdown(rows, ratios, info, extra, command) -> str:
    L = ["# Benchmarks (issues 10, 14)", "", f"Command: `{command}`", "",
         "Machine (shared; compare ratios, not seconds): " + ", ".join(f"{k} {v}" for k, v in info.items()), "",
         "Error norm: per signal max over the reference time grid of |y - y_ref| / max |y_ref| (run linearly "
         "interpolated on the reference grid); a run's error is the max over the case's signals.", ""]
    for case, meta in extra["cases"].items():
        L += [f"## {case}", "", meta["description"], "", f"Signals: {', '.join(meta['signals'])}", "",
              "| master | step / tolerance | wall [s] | error | error / tolerance | status |", "|---|---|---|---|---|---|"]
        for r in rows:
            if r["case"] == case:
                per_tol = _fmt(r["error"] / r["setting"]) if r["master"] in TOLERANCE_MASTERS else "-"
                L.append(f"| {r['master']} | {_fmt(r['setting'])} | {_fmt(r['wall_s'])} | {_fmt(r['error'])} | "
                         f"{per_tol} | {r['status']} |")
        L += ["", f"At {extra['target']:g} relative error (log-log interpolation along each master's curve; "
              "ratio = wall time / the fastest master's at that error, measured in the same run):", "",
              "| master | wall at target [s] | x fastest | note |", "|---|---|---|---|"]
        for m, (w, note, ratio) in ratios[case].items():
            L.append(f"| {m} | {_fmt(w)} | {_fmt(ratio)} | {note} |")
        L.append("")
    cell = extra.get("cell")
    if cell:
        L += ["## Reduced vs full cell model", "", cell["setup"], "",
              f"reduced {cell['reduced']['wall_s']:.3g} s (D {cell['reduced']['D_final']:.4f}), full "
              f"{cell['full']['wall_s']:.3g} s (D {cell['full']['D_final']:.4f}): full / reduced = "
              f"**{cell['ratio_full_over_reduced']:.3g}**", ""]
    rt = extra.get("realtime")
    if rt:
        L += ["## Real time (main job)", "", rt["setup"] + "; device time / wall time of the simulation (summary.json), "
              "masters interleaved in one process:", "",
              "| camera | master | real-time factor | per CPU s | wall [s] | master steps | solver steps | capture [s] | "
              "loss [s] | position vs reference, RMS [um] | error |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        for camera in ("ideal", "render"):
            for name, r in rt[camera].items():
                L.append(f"| {camera} | {name} | {_fmt(r['realtime'])} | {_fmt(r.get('realtime_cpu'))} | "
                         f"{_fmt(r['wall_s'])} | {_fmt(r.get('master_steps'))} | {_fmt(r.get('solver_steps'))} | "
                         f"{_fmt(r['capture_time_s'])} | {_fmt(r['loss_time_s'])} | "
                         f"{_fmt(r.get('position_rms_um'))} | {r['error'] or ''} |")
        L.append("")
    fsi = extra.get("fsi")
    if fsi:
        L += ["## Main job with the full FSI cell", "", fsi["setup"], "",
              f"reduced {fsi['reduced']['wall_s']:.3g} s wall / {fsi['reduced']['cpu_s']:.3g} s CPU, full "
              f"{fsi['full']['wall_s']:.3g} s wall / {fsi['full']['cpu_s']:.3g} s CPU: full / reduced (CPU) = "
              f"**{fsi['ratio_full_over_reduced']:.3g}**", ""]
    fmu = extra.get("fmu")
    if fmu:
        L += ["## Native vs FMU components", ""]
        if "error" in fmu:
            L += [f"not measured: {fmu['error']}", ""]
        else:
            L += ["fmus.overhead twins (each component and its FMU export fed the same inputs in one Jacobi "
                  "run of bench_fluidic_valve); median per-step times [us]:", "",
                  "| component | native do_step | FMU do_step | native set_inputs | FMU set_inputs |", "|---|---|---|---|---|"]
            for n, r in fmu["rows"].items():
                L.append(f"| {n} | {r['native_do_step_us']:.1f} | {r['fmu_do_step_us']:.1f} | "
                         f"{r['native_set_inputs_us']:.1f} | {r['fmu_set_inputs_us']:.1f} |")
            L += ["", f"sum over components, FMU / native = **{fmu['ratio_fmu_over_native']:.3g}**", ""]
    floor = extra.get("fmu_floor")
    if floor:
        L += ["## FMU wrapper over pythonfmu's floor", "",
              f"minimal pythonfmu FMU (u -> y), median per set + step + get, interleaved blocks: bare fmpy "
              f"{floor['bare_us']:.1f} us, cosim.fmu {floor['wrapper_us']:.1f} us, ratio **{floor['ratio']:.3g}** "
              "(target <= 2)", ""]
    sk = extra.get("skipping")
    if sk:
        L += ["## Skipping (pruning to the requested outputs)", "",
              "scenarios/bench_device_open_loop.yaml (bench_fluidic_valve + transport + reduced cell + ideal camera, "
              "no controller):", "",
              "| request | instantiated | pruned | recorded signals | rows | wall [s] | speed-up |", "|---|---|---|---|---|---|---|"]
        for r in sk:
            L.append(f"| {r['variant']} | {len(r['components'])} | {', '.join(r['pruned']) or '-'} | "
                     f"{len(r['recorded'])} | {r['rows_recorded']} | {r['wall_s']:.3g} | {r['speedup']:.3g} |")
        L.append("")
    return "\n".join(L) + "\n"


def bench(quick: bool, out: Path, target: float, log=print, only: list[str] | None = None) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    info = machine_info()
    log(f"machine: {info}")
    cases = {
        "fluidic_valve": dict(
            scenario=SCEN / "bench_fluidic_valve.yaml",
            base=["duration=0.15 s" if quick else "duration=0.4 s", "outputs=[%s]" % ", ".join(FLUIDIC_SIGNALS),
                  "summary={}"],
            reference="master={type: monolithic, step: 1 ms, rtol: 1e-8}",
            steps=[2e-3, 5e-4] if quick else [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1e-4],
            tolerances=[1e-2, 1e-3] if quick else [1e-2, 1e-3, 1e-4, 1e-5, 1e-6],
            rates={"pump_main": 4, "pump_cell": 4},
            signals=FLUIDIC_SIGNALS,
            description="Pumps + chip + two membrane valves (left driven onto its leak gap), "
                        "reference: the fair monolithic Radau, rtol 1e-8."),
        "hold_and_ramp": dict(
            scenario=SCEN / "hold_and_ramp.yaml",
            base=HR_FAST + ["duration=4 s" if quick else "duration=5 s"],
            steps=[2e-3, 1e-3] if quick else [2e-3, 1e-3, 5e-4],
            tolerances=[1e-2, 1e-3] if quick else [1e-2, 1e-3, 1e-4],
            rates={"pump_main": 4, "pump_cell": 4, "cell": 4},
            hybrid_step=HR_HYBRID_STEP,
            cvodes_co_simulate=HR_COSIM_PARTS,
            signals=HR_SIGNALS,
            description="The whole device (ideal camera, reduced cell), shortened to fill, inject and capture. "
                        "Reference: Gauss-Seidel at 1/10 of the smallest step."),
    }
    cases["hold_and_ramp"]["reference"] = "master={type: gauss_seidel, step: %r s}" % (min(cases["hold_and_ramp"]["steps"]) / 10)
    if only:
        cases = {k: v for k, v in cases.items() if k in only}
    rows, ratios = [], {}
    meta = {}
    for case, c in cases.items():
        try:
            r, m = work_precision(case, c["scenario"], c["base"], c["signals"], c["reference"], c["steps"],
                                  c["tolerances"], c["rates"], log, c.get("hybrid_step", 1e-3),
                                  c.get("cvodes_co_simulate"))
        except Exception as exc:  # noqa: BLE001
            log(f"{case}: not benchmarked: {exc}")
            meta[case] = {"description": c["description"] + f" NOT RUN: {exc}", "signals": c["signals"]}
            ratios[case] = {}
            continue
        rows += r
        meta[case] = {"description": c["description"], "signals": c["signals"]}
        ratios[case] = {}
        at = {mname: equal_error_time([x for x in r if x["master"] == mname], target) for mname in MASTERS}
        best = min((w for w, _ in at.values() if w == w), default=math.nan)
        ratios[case] = {mname: (w, note, w / best if w == w else math.nan) for mname, (w, note) in at.items()}
    extra = {"cases": meta, "target": target}
    if not only or "cell" in only:
        try:
            extra["cell"] = cell_transient(quick)
            log(f"cell: {extra['cell']}")
        except Exception as exc:  # noqa: BLE001
            log(f"cell transient failed: {exc}")
    if not only or "camera" in only or "realtime" in only:
        extra["realtime"] = realtime(quick, log)
    if not only or "fsi" in only:
        extra["fsi"] = fsi_main_job(quick)
        log(f"fsi: {extra['fsi']}")
    if not only or "fmu" in only:
        extra["fmu"] = fmu_overhead(quick, out / "fmus")
        log(f"fmu: {extra['fmu'].get('ratio_fmu_over_native', extra['fmu'].get('error'))}")
        extra["fmu_floor"] = fmu_floor(quick)
        log(f"fmu_floor: {extra['fmu_floor']['ratio']:.3g}")
    if not only or "skipping" in only:
        extra["skipping"] = skipping(quick, log)
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(out / "bench.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow(r)
    if rows:
        plot(rows, out / "work_precision.png", target)
    command = "cosim bench" + (" --quick" if quick else "") + f" --out {out}"
    (out / "BENCH.md").write_text(markdown(rows, ratios, info, extra, command))
    result = {"command": command, "machine": info, "target": target, "cases": {}, "realtime": extra.get("realtime"),
              "extra": {k: v for k, v in extra.items() if k not in ("cases", "realtime", "target")}}
    for case in meta:
        result["cases"][case] = {
            "description": meta[case]["description"], "signals": meta[case]["signals"],
            "runs": [{k: r.get(k) for k in ("master", "setting", "wall_s", "error", "steps", "rejected", "status")}
                     for r in rows if r["case"] == case],
            "at_target": {m: {"wall_s": w, "x_fastest": x, "note": n} for m, (w, n, x) in ratios.get(case, {}).items()}}
    (out / "bench.json").write_text(json.dumps(_jsonable(result), indent=1) + "\n")
    return result


def cmd_bench(args) -> int:
    bench(args.quick, Path(args.out), args.target, only=args.only)
    print(f"written: {args.out}/bench.json, bench.csv, BENCH.md, work_precision.png")
    return 0


def register_cli(subparsers) -> None:
    p = subparsers.add_parser("bench", help="work-precision benchmarks of the masters (issue 10)",
                              description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="short runs, fewer steps (CI smoke test)")
    p.add_argument("--out", default="results/bench", help="output folder")
    p.add_argument("--target", type=float, default=1e-3, help="relative error for the equal-error ratios")
    p.add_argument("--only", nargs="*", default=None,
                   help="subset: fluidic_valve hold_and_ramp cell realtime fsi fmu skipping")
    p.set_defaults(func=cmd_bench)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(cmd_bench(argparse.Namespace(quick="--quick" in sys.argv, out="results/bench", target=1e-3, only=None)))

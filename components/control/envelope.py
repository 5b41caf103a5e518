"""``cosim envelope SCENARIO``: the highest strain rate held for a whole hold at constant e.

For each frame rate and control law, the highest constant strain rate at which the full
device (the scenario: pumps, chip, valves, transport, cell, rendered camera, controller)
holds the cell for ``--hold`` seconds, found by bisection on full-device runs.  A limit is
measured at a constant setting, never read off a ramp: each run captures at low e
(``--capture-eT``: the saddle grows at most e^(e T) per frame while the track is
confirmed), climbs to the test level in ``--steps`` constant-level steps of ``--step-hold``
each (geometric in e), and holds the test level; the point *holds* only if the test level
is completed (the supervisor moves past it) in every plant-gain case.

Capture and steps per frame rate (the defaults, ``auto``): the capture budget the longer of 3 s
and 120 frames (8 s at 15 fps); capture e T = 0.3 up to 60 fps,
0.1 above (at 500 fps e T = 0.3 is 150 1/s, within 10 % of the highest first level the
valves can be biased for); steps = the fewest, at least 3, whose first step is at most 0.92x
that highest first level, which the commissioning itself finds by bisection
(:meth:`Plan.first_level_reach`, 164.6 1/s for the main job's device: above it the chamber
pressure holds the membranes wider than the design gap at the command limit and the set-up
refuses).  The 0.92 is measured (scenarios/results/envelope.md, session 11, s11-d): at 1000 fps
a first step of 162.6 1/s (0.99x the reach, bias 7 mV under the command limit) clipped one
valve in 18-20 % of frames and lost the 0.7 case; 149.2 1/s (0.907x, 5 steps to 740 1/s) held.

Plant-gain error: the controller's model gain is G / f (``model_gain_factor`` = 1/f on the
gain and its schedule against e, both commissioned by each run over its own levels: a
schedule commissioned once for all runs, at another first level and so another bias, lost
the nominal-gain runs at 26.9 and 30.8 1/s; commissioned by the run itself, 26.9 1/s held) for the true-to-model ratios f in
``--gain-factors`` (default 1, 0.7, 1.3: +-30 %; the first is the nominal case, run first:
the others run only where it held); a test level holds only if every case holds.  The strain rate of a level is the model's (commanded flow through the chip
coefficients, e = alpha q / (2 W^2 D)); the measured value is the chip's mean over the last
half of the level.

Bisection: the bracket [0.85 L, 1.1 L] about L, the robust linearised limit of ``cosim
tune-controller`` for the law (its tuning file's ``limits``, scaled as e T to the frame rate; the
robust and scheduled laws: the robust schedule's limit at that frame rate).  The device's rows
fell at 0.94-1.03 L (session 12: 12.18 / 49.31 / 404.6 / 740 1/s against L = 12.0 / 50.68 /
392.2 / 784.4 at 15 / 60 / 500 / 1000 fps), so one round's points, 0.93 L and 1.01 L, bracket
the row; without a tuned limit [capture e, top_eT / T] (default top_eT = 1.0).  Each round cuts
it into three in log e, its two interior points run in parallel (each with all its gain cases) through
the sweep machinery's ``run_point`` on a process pool; a round that loses both continues below
lo, down to the capture e.  To keep a round short: each run stops one frame after its
supervisor is DONE or LOST (``stop_when_decided``), a run not captured within
``--capture-budget`` after the inject is lost (``capture_timeout``), and the cell is released
``--junction-distance`` 1.5 mm from the centre (the main job's 3 mm takes 4.4 s to arrive,
1.5 mm 2.6 s; the held levels do not depend on it).
Then one run at half the envelope (nominal gain) gives the position RMS there.

Cameras: up to 60 fps the scenario's camera at that rate; above, the Kodak Motion Corder
SR in bright field with a 256 px wide ROI (240 rows at 500 fps, 120 at 1000 fps, thesis 4.4;
as in scenarios/camera_rate.yaml), the tracker's field of view set to that ROI.  The
scenario's master is kept.  The cell transport must be co-integrated in the hybrid block (the
main job's default): co-simulated, it sees the stagnation point as a straight line over each
communication interval while the two-way valve moves it within ~0.1 ms of a DAC update, so
over the 1 ms interval the DAC bounds the step to, the first frame after a command keeps about
half of its response at 1000 fps, an unmodelled ~half frame of delay (600 1/s lost at 465 1/s
with a 2 ms step, at 531 with 0.5 ms, held with 0.25 ms; co-integrated at the main job's
master: held, in 0.44x the wall of 0.25 ms; scenarios/results/envelope/s7b_highfps.md).

Outputs in ``--out`` (default results/envelope/<scenario>): ``envelope.json``
{"fps": {"60": {"law": best, "e_max_per_s": .., "rms_um": .., "laws": {law: {...,
"points": [...]}}}}, "bounds": {...}} and ``envelope.png`` (e_max against fps with the
theoretical bounds: P control with a hold ln 2 / T, a delayed PD ln 3 / T, the robust
linearised LQG limit of :func:`components.control.tuning.max_strain_rate_lqg` for the
scenario's design model, and the ceiling no LTI controller can pass for the gain cases'
ratio max/min, :func:`components.control.gain_margin_bound.max_strain_rate_bound`).
"""
from __future__ import annotations

import concurrent.futures as cf
import json
import math
import os
import sys
import time
from pathlib import Path

from cosim.scenario import ScenarioError, read_scenario
from cosim.sweep import run_point
from cosim.units import UnitError, parse_quantity

AUTO_CAPTURE_ET = (0.3, 0.1)     # capture e T up to 60 fps, above (module docstring)
MIN_STEPS = 3                    # constant-level steps from capture to the test level, at least
FIRST_STEP_MARGIN = 0.92         # first step <= this x the highest biasable first level (measured)
BRACKET_ABOUT_TUNED = (0.85, 1.1)  # the bisection's bracket about the tuned linear limit (module docstring)
OUTPUTS = ["status", "highest_strain_rate_held_per_s", "position_error_rms_um", "loss_reason",
           "loss_strain_rate_per_s", "capture_time_s", "levels_completed", "strain_rate_estimate_error_rel"]


def _controller(raw: dict) -> tuple[str, dict]:
    for name, comp in (raw.get("components") or {}).items():
        if str(comp.get("type", "")).endswith("controller:TrackerController"):
            return name, comp.get("parameters") or {}
    raise ScenarioError("components", None, "no components.control.controller:TrackerController")


def _camera_name(raw: dict) -> str:
    for name, comp in (raw.get("components") or {}).items():
        if str(comp.get("type", "")).endswith("camera:Camera"):
            return name
    raise ScenarioError("components", None, "no components.camera.camera:Camera")


def _si(value, unit: str) -> float:
    return float(value) if isinstance(value, (int, float)) else parse_quantity(str(value), unit)


class Plan:
    """The overrides of one envelope run, from the scenario and the command line."""

    def __init__(self, scenario: Path, args):
        from components.control.strain_rate_estimate import StrainRateEstimator

        _, raw = read_scenario(scenario, list(args.set or []))   # assembled, commissioned
        self.ctl, params = _controller(raw)
        self.scenario, self.args = scenario, args
        self._reach, self._bias_ok = {}, {}
        self.schedule = params.get("plant_gain_schedule") or []
        self.cam = _camera_name(raw)
        if not params.get("flow_model"):
            raise ScenarioError(f"components.{self.ctl}.parameters.flow_model", None,
                                "the envelope needs the controller's chip model (flow_model)")
        self.per_flow = StrainRateEstimator(params["flow_model"], _si(params.get("flow_model_gap", 0.0), "m")).per_flow
        self.delta_max = _si(params.get("delta_max", "2 V"), "V")
        self.tuned = _tuned_limits(scenario, params.get("tuning") or "")

    def capture_eT(self, fps: float) -> float:
        """``--capture-eT``, or (auto) 0.3 up to 60 fps and 0.1 above."""
        v = self.args.capture_eT
        return float(v) if v is not None else (AUTO_CAPTURE_ET[0] if fps <= 60.0 else AUTO_CAPTURE_ET[1])

    def capture_budget(self, fps: float) -> float:
        """``--capture-budget`` [s], or (auto) the longer of 3 s and 120 frames (8 s at 15 fps,
        where the confirmed track and the low-e capture need that many frames)."""
        v = self.args.capture_budget
        return float(v) if v is not None else max(3.0, 120.0 / fps)

    def steps(self, fps: float, e: float) -> int:
        """``--steps``, or (auto) the fewest constant-level steps, at least 3, from the capture
        e to ``e`` whose first step is at most FIRST_STEP_MARGIN x the highest first level the
        valves can be biased for (:meth:`first_level_reach`, bisected only where 3 steps do not
        already leave the margin)."""
        if self.args.steps is not None:
            return int(self.args.steps)
        e_cap = self.capture_eT(fps) * fps
        first = e_cap * (e / e_cap) ** (1.0 / MIN_STEPS)
        if e <= e_cap or self._biasable(fps, first / FIRST_STEP_MARGIN):
            return MIN_STEPS
        e1 = FIRST_STEP_MARGIN * self.first_level_reach(fps)
        if e1 <= e_cap:
            raise ScenarioError("--capture-eT", f"{self.capture_eT(fps):g}", f"capture at {e_cap:.4g} 1/s is above "
                                f"{FIRST_STEP_MARGIN:g}x the highest first level the valves can be biased for")
        return max(MIN_STEPS, math.ceil(math.log(e / e_cap) / math.log(e1 / e_cap) - 1e-9))

    def _biasable(self, fps: float, e: float) -> bool:
        """The commissioning can bias the valves for a first level at ``e`` (a one-level set-up)."""
        key = (fps, round(e, 9))
        if key not in self._bias_ok:
            try:
                read_scenario(self.scenario, self.overrides(fps, "lqg", e, 1.0, steps=1))
                self._bias_ok[key] = True
            except ScenarioError:
                self._bias_ok[key] = False
        return self._bias_ok[key]

    def first_level_reach(self, fps: float) -> float:
        """The highest first-level strain rate the commissioning can bias the valves for at
        ``fps`` [1/s]: bisection in log e to 1 % on one-level set-ups, from the capture e up."""
        if fps not in self._reach:
            lo = self.capture_eT(fps) * fps
            hi = 2.0 * lo
            while self._biasable(fps, hi) and hi < 1e5:
                lo, hi = hi, 2.0 * hi
            while hi / lo > 1.01:
                mid = math.sqrt(lo * hi)
                lo, hi = (mid, hi) if self._biasable(fps, mid) else (lo, mid)
            self._reach[fps] = lo
        return self._reach[fps]

    def bracket(self, fps: float, law: str) -> tuple[float, float]:
        """[lo, hi] of the bisection: BRACKET_ABOUT_TUNED x the tuner's robust linearised limit
        of ``law`` at this frame rate (as e T at its frame period: the delay sets the scale; the
        robust and scheduled laws: the robust schedule's limit at this frame rate); without a
        tuned limit (or one outside them) [the capture strain rate, top_eT / T]."""
        T = 1.0 / fps
        if self.args.bracket:
            return tuple(self.args.bracket)
        lo, hi = self.capture_eT(fps) / T, self.args.top_eT / T
        e_tuned = self.tuned.get("robust", {}).get(f"{fps:g}", 0.0) if law in ("robust", "scheduled") else \
            (self.tuned.get(law) or 0.0) / T
        if lo < e_tuned < hi:
            return tuple(f * e_tuned for f in BRACKET_ABOUT_TUNED)
        return lo, hi

    def q_of(self, e: float) -> str:
        return f"{e / self.per_flow * 60e9:.6g} uL/min"

    def overrides(self, fps: float, law: str, e: float, factor: float, steps: int | None = None) -> list[str]:
        a, c, cam = self.args, f"components.{self.ctl}.parameters", f"components.{self.cam}.parameters"
        T = 1.0 / fps
        capture_eT = self.capture_eT(fps)
        e_cap = capture_eT / T
        n = steps if steps is not None else self.steps(fps, e)
        levels = [dict(q=self.q_of(e_cap * (e / e_cap) ** (i / n)), hold=f"{a.step_hold} s") for i in range(1, n)]
        levels.append(dict(q=self.q_of(e), hold=f"{a.hold} s"))
        # fill 0.5 s + inject <= 1 s (the device), then capture within capture_budget, hold 0.5 s, the steps
        budget = self.capture_budget(fps)
        duration = 1.5 + budget + 0.5 + (n - 1) * a.step_hold + a.hold + 0.3
        ov = [f"duration={duration:.3f} s",
              f"{cam}.frame_rate={fps:g} Hz", f"{c}.frame_rate={fps:g} Hz", f"{c}.latency={T * 1e3:.6g} ms",
              f"{c}.law={law}", f"{c}.capture_eT={capture_eT:g}", f"{c}.hold_time=0.5 s",
              f"{c}.model_gain_factor={1.0 / factor:.6g}",
              f"{c}.levels={json.dumps(levels)}", f"{cam}.fidelity={a.camera}",
              f"{c}.capture_timeout={budget:g} s", f"{c}.stop_when_decided=1",
              f"parameters.junction_distance={a.junction_distance}"]
        if fps > 60.0:
            rows = 240 if fps <= 500.0 else 120
            ov += [f"{cam}.camera=kodak_sr_1000", f"{cam}.contrast=brightfield", f"{cam}.roi_width=256",
                   f"{cam}.roi_height={rows}", f"{c}.fov_half_x=79.36 um", f"{c}.fov_half_y={rows * 0.31:.4g} um"]
        return ov + list(a.set or [])


def _tuned_limits(scenario: Path, tuning: str) -> dict:
    """{law: e T} of the robust linearised limits in the controller's tuning file (limits of
    ``cosim tune-controller``, at its design frame period), and "robust": {fps: e [1/s]} of
    the robust law's schedules; {} without a file."""
    import yaml

    f = next((c for c in (scenario.parent / tuning, Path(__file__).resolve().parents[2] / tuning)
              if tuning and c.is_file()), None)
    if f is None:
        return {}
    data = yaml.safe_load(f.read_text()) or {}
    T = float((data.get("design") or {}).get("frame_period", 0.0))
    lim = data.get("limits") or {}
    return {law: float(lim[f"{law}_max_strain_rate"]) * T for law in ("pid", "lqr", "lqg")
            if T > 0 and f"{law}_max_strain_rate" in lim} | ({"frame_period": T} if T > 0 else {}) | \
        {"robust": {k: float(v) for k, v in (lim.get("robust_max_strain_rate") or {}).items()}}


def case_held(case: dict, steps: int) -> bool:
    """One gain case of a tested point completed its ramp (every step and the test level)."""
    return case.get("run_status", "ok") == "ok" and case["status"] == "completed_ramp" and \
        (case["levels_completed"] or 0) >= steps


def nominal_max(points: list, steps: int | None) -> float:
    """Highest tested e held by the nominal-gain case alone (what the gain error costs): the
    case of gain factor 1.0, wherever it sits among a point's cases (a point's own ``steps``
    where it has them, else ``steps``)."""
    return max((p["e_per_s"] for p in points for c in p["cases"]
                if c["gain_factor"] == 1.0 and case_held(c, p.get("steps") or steps)), default=0.0)


def row_rank(entry: dict) -> tuple:
    """The order of the laws for a frame rate's row: the highest e_max, then (a tie) the
    lower position RMS at half the envelope."""
    half = entry.get("rms_half_um")
    return entry.get("e_max_per_s") or 0.0, -(half if half is not None else math.inf)


def _held(rec: dict, n_levels: int) -> bool:
    """The run completed its ramp: every step and the test level held for their whole hold."""
    out = rec.get("outputs", {})
    return rec.get("status") == "ok" and out.get("status") == "completed_ramp" and \
        (out.get("levels_completed") or 0) >= n_levels


def envelope(scenario: Path, args, log=print, save=None) -> dict:
    plan = Plan(scenario, args)
    factors = args.gain_factors
    pool = cf.ProcessPoolExecutor(max_workers=args.workers) if args.workers > 1 else None
    result = {"scenario": str(scenario), "hold_s": args.hold, "steps": args.steps or "auto", "gain_factors": factors,
              "camera": args.camera, "fps": {}}

    def run_many(jobs):
        """[(fps, law, e, f, steps)] -> records, in parallel on the pool."""
        ovs = [plan.overrides(*j) for j in jobs]
        if pool is None:
            return [run_point(str(scenario), ov, OUTPUTS) for ov in ovs]
        return list(pool.map(run_point, [str(scenario)] * len(ovs), ovs, [OUTPUTS] * len(ovs)))

    try:
        for fps in args.fps:
            T = 1.0 / fps
            row = {"laws": {}}
            for law in args.laws:
                lo, hi = plan.bracket(fps, law)
                points = []
                lo_ok = None
                for rnd in range(args.rounds):
                    r = hi / lo
                    es = [lo * r ** (1 / 3), lo * r ** (2 / 3)]
                    t0 = time.perf_counter()
                    # the nominal case first; the gain-error cases only where it held
                    ns = [plan.steps(fps, e) for e in es]
                    first = run_many([(fps, law, e, factors[0], n) for e, n in zip(es, ns)])
                    more = [i for i, c in enumerate(first) if _held(c, ns[i])]
                    rest = iter(run_many([(fps, law, es[i], f, ns[i]) for i in more for f in factors[1:]]))
                    held = []
                    for i, e in enumerate(es):
                        cases = [first[i]] + ([next(rest) for _ in factors[1:]] if i in more else [])
                        ok = len(cases) == len(factors) and all(_held(c, ns[i]) for c in cases)
                        held.append(ok)
                        points.append(dict(e_per_s=round(e, 3), steps=ns[i], held=ok, cases=[
                            dict(gain_factor=f, **{k: c.get("outputs", {}).get(k) for k in OUTPUTS},
                                 run_status=c.get("status"), reason=c.get("reason", ""))
                            for f, c in zip(factors, cases)]))
                    log(f"  {fps:g} fps {law}: round {rnd + 1}: " + ", ".join(
                        f"{e:.1f} 1/s {'held' if h else 'lost'}" for e, h in zip(es, held))
                        + f"  ({time.perf_counter() - t0:.0f} s)")
                    if held[1]:
                        lo, lo_ok = es[1], points[-1]
                    elif held[0]:
                        lo, hi, lo_ok = es[0], es[1], points[-2]
                    else:                    # below the bracket: search down to the capture e
                        lo, hi = (plan.capture_eT(fps) / T if lo_ok is None else lo), es[0]
                e_max = lo if lo_ok is not None else 0.0
                entry = dict(e_max_per_s=round(e_max, 3), bracket_per_s=[round(lo, 3), round(hi, 3)],
                             e_max_nominal_gain_per_s=nominal_max(points, None),
                             measured_e_per_s=None, rms_um=None, rms_half_um=None, points=points)
                if lo_ok is not None:
                    nominal = lo_ok["cases"][0]
                    entry["measured_e_per_s"] = nominal["highest_strain_rate_held_per_s"]
                    entry["rms_um"] = nominal["position_error_rms_um"]
                    n_half = plan.steps(fps, 0.5 * e_max)
                    half = run_many([(fps, law, 0.5 * e_max, factors[0], n_half)])[0]
                    entry["rms_half_um"] = half.get("outputs", {}).get("position_error_rms_um") \
                        if _held(half, n_half) else None
                row["laws"][law] = entry
                log(f"  {fps:g} fps {law}: e_max {e_max:.1f} 1/s (bracket {lo:.1f}..{hi:.1f}), "
                    f"RMS at half {entry['rms_half_um']}")
            best = max(row["laws"], key=lambda k: row_rank(row["laws"][k]))
            b = row["laws"][best]
            row.update(law=best, e_max_per_s=b["e_max_per_s"], rms_um=b["rms_um"], rms_half_um=b["rms_half_um"])
            result["fps"][f"{fps:g}"] = row
            if save is not None:
                save(result)                 # a long study keeps what it has measured
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    return result


def theory_bounds(scenario: Path, fps_list, delta_max: float, schedule=(), tuned=None,
                  gain_ratio: float = 1.3 / 0.7) -> dict:
    """Per frame rate: the P-with-hold bound ln 2 / T, the robust linearised LQG limit (G of
    ``schedule``; at the tuning file's frame period its recorded limit, ``tuned`` of
    :func:`_tuned_limits`) and the ceiling for ANY LTI controller holding the plant-gain
    ratio ``gain_ratio`` (:mod:`components.control.gain_margin_bound`, on the design model)."""
    from components.control.design_plant import gain_schedule
    from components.control.gain_margin_bound import max_strain_rate_bound
    from components.control.tuning import design_from_scenario, max_strain_rate_lqg

    design, _, _ = design_from_scenario(scenario)
    gain_at = gain_schedule(list(schedule), design.plant_gain)
    out = {}
    for fps in fps_list:
        T = 1.0 / fps
        d = design.with_(frame_period=T, latency=T)
        tuned = tuned or {}
        if "lqg" in tuned and math.isclose(tuned["frame_period"], T, rel_tol=1e-3):
            lqg = tuned["lqg"] / T
        else:
            lqg = max_strain_rate_lqg(d, delta_max, gain_at=gain_at)
        out[f"{fps:g}"] = dict(p_with_hold=math.log(2.0) / T, lqg_linear_robust=lqg)
        if gain_ratio > 1.0:                 # one gain case: no interval to hold
            out[f"{fps:g}"].update(lti_gain_robust=max_strain_rate_bound(d, gain_ratio), gain_ratio=gain_ratio)
    return out


def plot(result: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fps = sorted(float(k) for k in result["fps"])
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    laws = sorted({law for r in result["fps"].values() for law in r["laws"]})
    for i, law in enumerate(laws):
        xs = [f for f in fps if law in result["fps"][f"{f:g}"]["laws"]]
        rows = [result["fps"][f"{f:g}"]["laws"][law] for f in xs]
        # e_max None: not measured with every gain case (a merge of nominal-gain rounds)
        line, = ax.plot(xs, [r["e_max_per_s"] or np.nan for r in rows], "os"[i % 2] + "-",
                        label=f"{law}: held {result['hold_s']:g} s in every gain case")
        # larger and drawn on top: where it equals e_max it rings the filled marker
        ax.plot(xs, [nominal_max(r["points"], result["steps"]) for r in rows], "os"[i % 2], mfc="none", ms=13,
                mew=1.5, color=line.get_color(), zorder=3, label=f"{law}: highest tested e held at the nominal gain")
    f_line = np.geomspace(10.0, 2000.0, 50)
    ax.plot(f_line, np.log(2.0) * f_line, "k--", lw=1, label="P with hold: e T = ln 2")
    ax.plot(f_line, np.log(3.0) * f_line, "k:", lw=1, label="delayed PD: e T = ln 3")
    bounds = result.get("bounds") or {}
    if bounds:
        bx = sorted(float(k) for k in bounds)
        ax.plot(bx, [bounds[f"{f:g}"]["lqg_linear_robust"] or np.nan for f in bx], "kx", ms=9,
                label="LQG, linearised, stable for every gain factor")
        lti = [f for f in bx if "lti_gain_robust" in bounds[f"{f:g}"]]
        if lti:
            ratio = bounds[f"{lti[0]:g}"]["gain_ratio"]
            ax.plot(lti, [bounds[f"{f:g}"]["lti_gain_robust"] for f in lti], "v-", color="0.4", lw=1.5,
                    label=f"any LTI controller, gain ratio {ratio:.3g} (Schwarz-Pick)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("frame rate [fps]")
    ax.set_ylabel("highest strain rate held [1/s]")
    ax.set_title(f"envelope: {Path(result['scenario']).stem} ({result['camera']} camera)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _floats(text: str, key: str) -> list[float]:
    try:
        vals = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ScenarioError(key, text[:40], "a comma-separated list of numbers") from None
    if not vals or any(not (v > 0 and math.isfinite(v)) for v in vals):
        raise ScenarioError(key, text[:40], "positive numbers")
    return vals


def cmd_envelope(args) -> int:
    scenario = Path(args.scenario)
    try:
        if not scenario.is_file():
            raise ScenarioError("scenario", str(scenario)[:60], "file not found")
        args.fps = _floats(args.fps, "--fps")
        args.gain_factors = _floats(args.gain_factors, "--gain-factors")
        if args.bracket is not None:
            args.bracket = _floats(args.bracket, "--bracket")
            if len(args.bracket) != 2 or args.bracket[0] >= args.bracket[1]:
                raise ScenarioError("--bracket", ",".join(map(str, args.bracket))[:40], "LO,HI with LO < HI")
        args.laws = [v.strip() for v in args.laws.split(",") if v.strip()]
        bad = [v for v in args.laws if v not in ("pid", "lqr", "lqg", "robust", "scheduled")]
        if bad or not args.laws:
            raise ScenarioError("--laws", ",".join(bad)[:40], "laws are pid, lqr, lqg, robust, scheduled")
        if args.camera not in ("render", "ideal"):
            raise ScenarioError("--camera", args.camera[:20], "render or ideal")
        plan = Plan(scenario, args)
        # every override must be valid before any run
        for fps in args.fps:
            for law in args.laws:
                lo, hi = plan.bracket(fps, law)
                for e in (lo, hi):
                    read_scenario(scenario, plan.overrides(fps, law, e, 1.0))
    except (ScenarioError, UnitError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else Path("results") / "envelope" / scenario.stem
    print(f"envelope {scenario.stem}: fps {args.fps}, laws {args.laws}, gain factors {args.gain_factors}, "
          f"hold {args.hold} s, {args.rounds} rounds, {args.workers} workers")
    def save(result):
        out.mkdir(parents=True, exist_ok=True)
        tmp = out / "envelope.json.part"
        tmp.write_text(json.dumps(result, indent=1) + "\n")
        os.replace(tmp, out / "envelope.json")
        plot(result, out / "envelope.png")

    result = envelope(scenario, args, save=save)
    if not args.no_bounds:
        result["bounds"] = theory_bounds(scenario, args.fps, plan.delta_max, plan.schedule, plan.tuned,
                                         max(args.gain_factors) / min(args.gain_factors))
    save(result)
    for k, r in result["fps"].items():
        print(f"  {k:>5} fps: {r['law']} e_max {r['e_max_per_s']:.1f} 1/s, RMS at half {r['rms_half_um']}")
    print(f"  wrote {out / 'envelope.json'} and {out / 'envelope.png'}")
    return 0


def register_cli(subparsers) -> None:
    p = subparsers.add_parser("envelope", help="highest strain rate held at constant e per frame rate and law")
    p.add_argument("scenario", help="a full-device scenario with a TrackerController (e.g. hold_and_ramp.yaml)")
    p.add_argument("--fps", default="15,60,500,1000", help="frame rates, comma-separated")
    p.add_argument("--laws", default="scheduled", help="control laws, comma-separated (pid, lqr, lqg, robust, "
                   "scheduled: the LQG below the tuned switch, the robust law above, the rows of the README)")
    p.add_argument("--gain-factors", default="1.0,0.7,1.3", help="true / model plant gain cases, nominal first")
    p.add_argument("--hold", type=float, default=5.0, help="hold at the test level [s]")
    p.add_argument("--steps", type=int, default=None, help="constant-level steps from capture to the test "
                   "level (default: the fewest, at least 3, whose first step the valves can be biased for)")
    p.add_argument("--step-hold", type=float, default=0.4, help="hold of each intermediate step [s]")
    p.add_argument("--capture-eT", type=float, default=None, help="capture at e T = this (default 0.3 up to "
                   "60 fps, 0.1 above)")
    p.add_argument("--capture-budget", type=float, default=None, help="device time from the end of the inject "
                   "allowed until capture [s] (capture_timeout; default the longer of 3 s and 120 frames)")
    p.add_argument("--junction-distance", default="1.5 mm", help="cell release distance from the centre "
                   "(the main job's 3 mm takes 4.3 s to arrive; the held level does not depend on it)")
    p.add_argument("--top-eT", type=float, default=1.0, help="upper end of the bracket, e T, for a law "
                   "without a tuned limit (with one: 0.85..1.1 x the limit)")
    p.add_argument("--bracket", default=None, help="LO,HI [1/s]: the bracket instead of the tuned limit "
                   "and top_eT (one frame rate; e.g. below a round that lost both points)")
    p.add_argument("--rounds", type=int, default=1, help="trisection rounds (two runs per gain case each)")
    p.add_argument("--camera", default="render", help="camera fidelity: render | ideal")
    p.add_argument("--workers", type=int, default=2, help="process pool size")
    p.add_argument("--set", action="append", help="extra key.path=value overrides for every run")
    p.add_argument("--no-bounds", action="store_true", help="skip the linearised theoretical bounds")
    p.add_argument("--out", default=None, help="output folder (default results/envelope/<scenario>)")
    p.set_defaults(func=cmd_envelope)

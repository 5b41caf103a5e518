"""Summary hook of scenarios/hold_and_ramp.yaml: held or lost, capture, D at the hold levels.

``summarise(results, scenario)`` reads the recorded signals (names ``component.signal``;
``time`` or ``t`` for the time axis) and returns

* ``status``, what happened, and ``status_reason``, why: "lost" (the controller's ``lost``
  flag rose; the reason is the LossReason), "not_captured" (never reached HOLD: the run
  ended in an earlier phase), "held_to_end" (captured, not lost, the run ended before the
  ramp was done: in HOLD or RAMP at some level), "completed_ramp" (reached DONE);
* ``capture_time_s``, ``loss_time_s`` (None if held), ``loss_reason`` (LossReason name),
  ``loss_strain_rate_per_s``;
* ``highest_strain_rate_held_per_s``: the highest ramp level held for its whole hold time
  (the controller moved on to the next level, or finished): that level's mean chip strain
  rate over its last half (settled): the change of ``chip.strain`` (the exact integral of the
  strain rate, components.fluidics.chip) over that time where it is recorded, else the time
  average of the strain rate's samples (per event: they miss the pump micro-steps' pulses
  between events and read 0.6 % low at the main job's top level); 0 if no level was completed.  A level on which the cell
  is lost does not count, nor the transient of a loss;
* ``levels_completed``: how many ramp levels were held for their whole hold time;
* ``strain_rate_estimate_error_rel``: per completed level, the controller's online estimate
  (time-averaged) against the chip's mean strain rate over the same time (worst |e_hat/e - 1|);
* ``D_at_hold_levels``: per ramp level, over the distinct camera frames of the last half of
  the level with a cell found: ``strain_rate`` (mean), ``D`` (mean of the camera's signed D
  along the flow axes, ``camera.D_meas``), ``D_true`` (mean of the model's signed D along the
  same axes, ``cell.D_x``, else ``cell.D``), ``D_sigma_frame`` (std of D_meas - D_true),
  ``n_frames``, ``D_sigma_mean`` = D_sigma_frame / sqrt(n_frames) (the standard error of the
  level mean: the signed estimator is unbiased, so this is the whole error bar apart from
  the background's fixed pattern, ``D_sigma_fixed`` = D_sigma_frame / sqrt(N_bg) with N_bg the
  camera's ``background_frames``, given when the scenario is known), ``D_bias`` = D - D_true
  (the remaining bias of this level) and, if recorded, ``D_abs`` (mean unsigned
  (a - b)/(a + b), the Rayleigh-biased value the summary used to report);
* ``position_error_rms_um``: RMS of the true cell x (transport.x) from the centre while held,
  time-averaged (the record is per event, not evenly spaced);
* ``volume_error_rel``: |V_pumped + V_displaced - (V_out + V_stored)| / V_pumped (volume conservation;
  V_stored the chip's and, where recorded, the separate tubings' ``tubing_*.volume_stored`` and the
  volume between them, ``volume_in_transit_rel`` = |sum tubing_*.volume_out - chip.volume_pumped| /
  V_pumped: what a co-simulation master has handed on from the tubings and the chip not yet
  received, ~ q h; 0 to the tolerance when the hybrid master co-integrates them).
"""
from __future__ import annotations

import math

import numpy as np

from cosim.run import time_mean


def _get(results, *names):
    for n in names:
        if n in results:
            return np.asarray(results[n], dtype=float)
    return None


def _not_lost_status(t, phase, held, level) -> dict:
    """Status of a run in which the cell was never lost, from the phase it reached."""
    from components.control.supervisor import Phase

    last = Phase(int(phase[-1])).name
    if not np.any(held):
        return dict(status="not_captured", status_reason=f"run ended at t = {t[-1]:.4g} s in phase {last}")
    if np.any(phase == Phase.DONE):
        return dict(status="completed_ramp", status_reason=f"ramp done at t = {t[int(np.argmax(phase == Phase.DONE))]:.4g} s")
    where = f" at level {int(level[-1])}" if level is not None and phase[-1] == Phase.RAMP else ""
    return dict(status="held_to_end", status_reason=f"run ended at t = {t[-1]:.4g} s in phase {last}{where}")


def _last_half(t, idx):
    """The samples of ``idx`` in the second half of its time span."""
    return idx[t[idx] >= 0.5 * (t[idx[0]] + t[idx[-1]])]


def _mean_rate(t, idx, e, strain):
    """Mean strain rate over the samples idx: the strain's change over their time, if recorded."""
    if strain is not None and t[idx[-1]] > t[idx[0]]:
        return float((strain[idx[-1]] - strain[idx[0]]) / (t[idx[-1]] - t[idx[0]]))
    return time_mean(t[idx], e[idx])


def _completed_levels(out, t, phase, level, lost, e, e_est, strain=None):
    """highest_strain_rate_held_per_s (and the estimate's error) from the levels held through."""
    from components.control.supervisor import Phase

    ramp = (phase == Phase.RAMP) & (lost < 0.5)
    done = bool(np.any(phase == Phase.DONE))
    errs = []
    out["levels_completed"] = 0
    for lv in np.unique(level[ramp]):
        if not (np.any(ramp & (level > lv)) or done):
            continue                                  # lost on (or still in) this level
        out["levels_completed"] += 1
        idx = _last_half(t, np.flatnonzero(ramp & (level == lv)))
        e_level = _mean_rate(t, idx, e, strain)
        out["highest_strain_rate_held_per_s"] = max(out["highest_strain_rate_held_per_s"], e_level)
        if e_est is not None:
            errs.append(abs(time_mean(t[idx], e_est[idx]) / e_level - 1.0))
    if errs:
        out["strain_rate_estimate_error_rel"] = max(errs)


def summarise(results, scenario=None) -> dict:
    from components.control.supervisor import Phase
    from components.control.tracker import LossReason

    t = _get(results, "time", "t")
    phase = _get(results, "controller.phase")
    lost = _get(results, "controller.lost")
    e = _get(results, "chip.strain_rate", "controller.strain_rate")
    x = _get(results, "transport.x", "controller.x_est")
    out = dict(status="not_captured", status_reason="no controller phase recorded", capture_time_s=None,
               loss_time_s=None, loss_reason=None, loss_strain_rate_per_s=None, highest_strain_rate_held_per_s=0.0,
               D_at_hold_levels=[], position_error_rms_um=None)
    if t is None or phase is None:
        return out
    lost = lost if lost is not None else (phase == Phase.LOST).astype(float)
    if np.any(lost > 0.5):
        i = int(np.argmax(lost > 0.5))
        out["status"] = "lost"
        out["loss_time_s"] = float(t[i])
        r = _get(results, "controller.loss_reason")
        if r is not None:
            out["loss_reason"] = LossReason(int(r[i])).name if int(r[i]) in LossReason._value2member_map_ \
                else "NEVER_ARRIVED"
        if e is not None:
            out["loss_strain_rate_per_s"] = float(e[i])
        out["status_reason"] = f"{out['loss_reason'] or 'lost'} at t = {t[i]:.4g} s"
    held = (phase >= Phase.HOLD) & (phase <= Phase.DONE) & (lost < 0.5)
    if out["status"] != "lost":
        out.update(_not_lost_status(t, phase, held, _get(results, "controller.level")))
    if np.any(held):
        out["capture_time_s"] = float(t[int(np.argmax(held))])
        if x is not None:
            out["position_error_rms_um"] = math.sqrt(time_mean(t[held], x[held] ** 2)) * 1e6
    level = _get(results, "controller.level")
    if level is not None and e is not None:
        _completed_levels(out, t, phase, level, lost, e, _get(results, "controller.strain_rate_est"),
                          _get(results, "chip.strain"))
    out["D_at_hold_levels"] = _D_per_level(results, t, phase, lost, e, _background_frames(scenario))
    vp = sum(v[-1] for v in (_get(results, "pump_main.volume"), _get(results, "pump_cell.volume"))
             if v is not None)
    vo, vs = _get(results, "chip.volume_out"), _get(results, "chip.volume_stored")
    if vp and vo is not None and vs is not None:
        vd = _get(results, "chip.volume_displaced")          # the membranes' swept volume (issue 15)
        into = vp + (vd[-1] if vd is not None else 0.0)
        stored = vs[-1] + sum(v[-1] for v in (_get(results, "tubing_main.volume_stored"),   # separate tubings
                                              _get(results, "tubing_cell.volume_stored")) if v is not None)
        delivered = [_get(results, f"tubing_{side}.volume_out") for side in ("main", "cell")]
        received = _get(results, "chip.volume_pumped")
        if received is not None and all(v is not None for v in delivered):
            # delivered by the tubings, not yet received by the chip: a co-simulation master
            # exchanges the chip's inflow once per step (0 to the tolerance when co-integrated)
            transit = sum(v[-1] for v in delivered) - received[-1]
            out["volume_in_transit_rel"] = float(abs(transit) / vp)
            stored += transit
        out["volume_error_rel"] = float(abs(into - (vo[-1] + stored)) / vp)
    return out


def _background_frames(scenario) -> int | None:
    try:
        return int(float(scenario["components"]["camera"]["parameters"].get("background_frames", 256)))
    except (KeyError, TypeError, ValueError):
        return None


def _D_per_level(results, t, phase, lost, e, n_bg) -> list[dict]:
    """Level means of the signed D against the model's (module docstring, D_at_hold_levels)."""
    from components.control.supervisor import Phase

    level = _get(results, "controller.level")
    D_meas = _get(results, "camera.D_meas")
    D_true = _get(results, "cell.D_x", "cell.D")
    D_abs, found = _get(results, "camera.D_abs"), _get(results, "camera.found")
    if level is None or D_meas is None:
        return []
    # a camera frame is held between deliveries: one sample per distinct frame
    new_frame = np.concatenate([[True], np.diff(D_meas) != 0])
    ramp = (phase == Phase.RAMP) & (lost < 0.5)
    rows = []
    for lv in np.unique(level[ramp]):
        idx = _last_half(t, np.flatnonzero(ramp & (level == lv)))
        idx = idx[new_frame[idx]]
        if found is not None:
            idx = idx[found[idx] > 0.5]
        if not len(idx):
            continue
        row = dict(strain_rate=float(np.mean(e[idx])) if e is not None else math.nan,
                   D=float(np.mean(D_meas[idx])), n_frames=int(len(idx)))
        if D_true is not None:
            err = D_meas[idx] - D_true[idx]
            row.update(D_true=float(np.mean(D_true[idx])), D_sigma_frame=float(np.std(err)),
                       D_sigma_mean=float(np.std(err) / math.sqrt(len(idx))),
                       D_bias=float(np.mean(err)))
            if n_bg:
                row["D_sigma_fixed"] = float(np.std(err) / math.sqrt(n_bg))
        if D_abs is not None:
            row["D_abs"] = float(np.mean(D_abs[idx]))
        rows.append(row)
    return rows


def report(arrays, summary, out_dir) -> None:
    """``report:`` hook of hold_and_ramp: hold_and_ramp.png (cell position, valve gaps,
    pressures, phase) and D_vs_strain_rate.png, written into ``out_dir``."""
    from pathlib import Path

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    g = lambda n: _get(arrays, n)
    t = g("time")
    if t is None:
        return
    fig, ax = plt.subplots(4, 1, figsize=(9, 11), sharex=True)
    for name, lab in (("transport.x", "cell x (true)"), ("controller.x_est", "cell x (estimate)"),
                      ("chip.x_stagnation", "stagnation point x")):
        v = g(name)
        if v is not None:
            ax[0].plot(t, v * 1e6, label=lab, lw=0.8)
    y = g("transport.y")
    if y is not None:
        ax[0].plot(t, np.clip(y * 1e6, -60, 60), label="cell y (clipped to +-60 um)", lw=0.8)
    ax[0].set_ylim(-60, 60)
    ax[0].set_ylabel("position (um)")
    ax[0].legend(fontsize=7, loc="upper left")
    ax[0].set_title(f"hold_and_ramp: {summary.get('status')}"
                    + (f", lost at {summary['loss_time_s']:.2f} s ({summary.get('loss_reason')}, "
                       f"e = {summary.get('loss_strain_rate_per_s') or 0:.1f} 1/s)"
                       if summary.get("loss_time_s") is not None else ""))
    for name in ("valve_left.gap", "valve_right.gap", "valve.gap_left", "valve.gap_right"):
        v = g(name)
        if v is not None:
            ax[1].plot(t, v * 1e6, label=name, lw=0.8)
    ax[1].set_ylabel("valve gap (um)")
    ax[1].legend(fontsize=7)
    for name in ("chip.p_inlet", "chip.p_centre", "chip.p_valve_left", "chip.p_valve_right"):
        v = g(name)
        if v is not None:
            ax[2].plot(t, v, label=name, lw=0.8)
    ax[2].set_ylabel("pressure (Pa gauge)")
    ax[2].legend(fontsize=7)
    e = g("chip.strain_rate")
    if e is not None:
        ax[3].plot(t, e, label="strain rate (1/s)", lw=0.8)
    ph = g("controller.phase")
    if ph is not None:
        ax3 = ax[3].twinx()
        ax3.step(t, ph, color="k", lw=0.6, where="post")
        ax3.set_yticks(range(7), ["fill", "inject", "capture", "hold", "ramp", "done", "lost"], fontsize=7)
    ax[3].set_ylabel("strain rate (1/s)")
    ax[3].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(out / "hold_and_ramp.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    rows = summary.get("D_at_hold_levels") or []
    if rows:
        er = [r["strain_rate"] for r in rows]
        ax.errorbar(er, [r["D"] for r in rows], yerr=[2 * r.get("D_sigma_mean", 0.0) for r in rows],
                    fmt="o", capsize=3, label="camera, signed D along x: level mean +- 2 s.e.")
        if "D_true" in rows[0]:
            ax.plot(er, [r["D_true"] for r in rows], "s-", label="cell model (true, along x)")
        if "D_abs" in rows[0]:
            ax.plot(er, [r["D_abs"] for r in rows], "x", color="0.5",
                    label="camera, unsigned (a-b)/(a+b): Rayleigh-biased")
    Dt, ph = g("cell.D_x") if g("cell.D_x") is not None else g("cell.D"), g("controller.phase")
    if e is not None and Dt is not None and ph is not None:
        m = (ph >= 3) & (ph <= 5)
        ax.plot(e[m], Dt[m], ",", color="0.6", label="model D along the run")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_title("D per hold level: measured vs true", fontsize=9)
    ax.set_xlabel("strain rate (1/s)")
    ax.set_ylabel("Taylor deformation D")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "D_vs_strain_rate.png", dpi=110)
    plt.close(fig)

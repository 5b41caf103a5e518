"""One 60 fps envelope run (as one_run.py) with the controller's per-frame internals recorded, and
optional one-change isolations of the places the model gain enters at run time (issue 16, s13-a).

Usage (repository root):
    python scenarios/results/envelope/s13a_probe.py E F RUN_DIR [--law scheduled] [--iso NAME ...] [key=value ...]
writes RUN_DIR/frames.npz (one row per controller sample) and prints the run's summary as JSON.

Isolations (each one change, applied only while the robust law is in control):
    tracker_true_gain  the tracker's x filter built with the TRUE gain (G x f) instead of the model's
                       G: its prediction, hence its gate and the y the law gets on a rejected frame,
                       no longer carry the -30 % B error (the law keeps the model G)
    no_gate            every found frame is associated (the gate, 13.8, set to 1e12): the law is fed
                       the measured centroid on every frame with a cell found
    freeze_gap         G stops following the e model's valve gap from the first robust frame (the
                       gap quantised at that frame is kept)
    camera_start       the camera before s13-a: sampled at the exposure START t_k, the midpoint state
                       extrapolated as x(t_k) + v(t_k) t_exp / 2 with the velocity at t_k, which misses
                       the command issued at t_k (the valves move the stagnation point ~0.1-0.8 ms
                       after it); the camera since s13-a images the state at t_k + t_exp / 2
Excitation (``--excite A``, volts): from ``--excite-from`` (default 5.8 s) a multisine of period 30
frames (2, 4, .. 28 Hz, Schroeder phases, RMS A) is added to the differential command after the
law and its limit (the valves get it); the law's history and the recorded ``applied`` carry
it, so the plant s -> y is identified from the cross-spectra with the excitation (the indirect
closed-loop method: y = P s, both driven by r; P = S_ry / S_rs), unbiased by the loop.
Recorded per frame: t, e (the laws'), G (model), gap (quantised), xm, found, used (associated),
nis (before the update), y (what the robust law got), delta (command), applied (differential the
valves get), robust (in control), x_hat, b_hat, misses, saturated, level.
"""
import argparse
import json
import math
from pathlib import Path

import numpy as np

from components.control import controller as ctl
from components.control.envelope import OUTPUTS, Plan
from cosim.sweep import run_point

import camera_before_s13a          # this folder (the script's own)

ap = argparse.ArgumentParser()
ap.add_argument("e", type=float)
ap.add_argument("factor", type=float)
ap.add_argument("run_dir")
ap.add_argument("--law", default="scheduled")
ap.add_argument("--steps", type=int, default=3)
ap.add_argument("--iso", action="append", default=[])
ap.add_argument("--hold", type=float, default=5.0, help="the top level's hold [s] (cosim envelope: 5)")
ap.add_argument("--excite", type=float, default=0.0)
ap.add_argument("--excite-from", type=float, default=5.8)
ap.add_argument("set", nargs="*")
a = ap.parse_intermixed_args()
unknown = set(a.iso) - {"tracker_true_gain", "no_gate", "freeze_gap", "camera_start"}
if unknown:
    raise SystemExit(f"unknown isolation {unknown}")

rows = []
Orig = ctl.TrackerController
orig_sample, orig_x_model, orig_follow, orig_law = Orig.sample, Orig._x_model, Orig._follow_gap, Orig._law
_harm = np.arange(1, 15)                                     # 2, 4, .. 28 Hz at 60 fps, period 30 frames
_phase = -np.pi * _harm * (_harm - 1) / len(_harm)           # Schroeder: low crest factor
_unit = np.sqrt(2.0 / len(_harm))


def excitation(t):
    if a.excite <= 0.0 or t < a.excite_from - 1e-9:
        return 0.0
    k = round((t - a.excite_from) * 60.0)
    return float(a.excite * _unit * np.sum(np.cos(2 * np.pi * _harm * k / 30.0 + _phase)))


def law(self, t, e):
    raw, sat = orig_law(self, t, e)
    self._probe_r = excitation(t)
    return raw, sat + self._probe_r


def x_model(self, e):
    A, B, Qc = orig_x_model(self, e)
    if "tracker_true_gain" in a.iso and self._robust_in_control(e):
        A, B = ctl.estimator_model(e, self._gain(e) / self.p.model_gain_factor, self.lags)
    return A, B, Qc


def follow_gap(self):
    if "freeze_gap" in a.iso and getattr(self, "_probe_robust_seen", False):
        return
    orig_follow(self)


def sample(self, t_k, u):
    if "no_gate" in a.iso:
        self.tracker.cfg.gate = 1e12
    xm, ym, found, tm = (float(v) for v in u[:4])
    self._probe_t, self._probe_r = t_k, 0.0
    orig_sample(self, t_k, u)
    tr = self.tracker
    e = max(self.e_used, self.p.strain_rate_min)
    rob = self.robust is not None and self._robust_in_control(e) and tr.kx is not None
    if rob:
        self._probe_robust_seen = True
    used = bool(found > 0.5 and tr.kx is not None and self._y_frame == xm)
    rows.append([t_k, self.e_used, self._gain(e), self._gap or math.nan, xm, found, used,
                 getattr(tr, "last_nis", math.nan), self._y_frame, self.delta,
                 self.history[-1][1], rob, tr.kx.x[0] if tr.kx is not None else math.nan,
                 tr.kx.x[-1] if tr.kx is not None else math.nan, tr.misses, float(self.saturated),
                 float(self.sup.level), self._probe_r])


Orig.sample, Orig._x_model, Orig._follow_gap, Orig._law = sample, x_model, follow_gap, law


if "camera_start" in a.iso:
    camera_before_s13a.patch()
args = argparse.Namespace(set=a.set, bracket=None, steps=a.steps, step_hold=0.4, capture_eT=0.3, capture_budget=3.0,
                          hold=a.hold, camera="render", junction_distance="1.5 mm")
scenario = "scenarios/hold_and_ramp.yaml"
ov = Plan(Path(scenario), args).overrides(60.0, a.law, a.e, a.factor)
rec = run_point(scenario, ov, OUTPUTS + ["status_reason", "device_time_s"], a.run_dir)
Path(a.run_dir).mkdir(parents=True, exist_ok=True)
cols = "t e G gap xm found used nis y delta applied robust x_hat b_hat misses saturated level r".split()
np.savez(Path(a.run_dir) / "frames.npz", data=np.array(rows, float), cols=np.array(cols))
rec["iso"], rec["excite"] = a.iso, a.excite
print(json.dumps(rec, default=str))

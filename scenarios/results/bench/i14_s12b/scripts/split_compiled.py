"""Where the compiled controller frame's CPU goes: process_time of the wrapped pieces over a replay
of session 9's record.py recording (the main job's controller inputs, open loop), frames 1-780
(frame 0 is reported in ab_parts.py).  Nested pieces are indented; a piece's time includes its
children's.

    python split_compiled.py RECORDING.pkl ROOT   # ROOT: the tree whose components is imported -> one JSON line
"""
import json
import os
import pickle
import sys
import time

sys.path.insert(0, sys.argv[2])
rec = pickle.load(open(sys.argv[1], "rb"))["controller"]
import components.control.controller as ctlmod  # noqa: E402
import components.control.strain_rate_estimate as sre  # noqa: E402
import components.control.tracker as trk  # noqa: E402

spent, calls = {}, {}


def wrap(obj, attr, key):
    f = getattr(obj, attr, None)
    if f is None:
        return

    def w(*a, **k):
        c0 = time.process_time()
        try:
            return f(*a, **k)
        finally:
            spent[key] = spent.get(key, 0.0) + time.process_time() - c0
            calls[key] = calls.get(key, 0) + 1
    setattr(obj, attr, w)


TC = ctlmod.TrackerController
try:                      # the compiled frame's glue (absent before this branch)
    from components.control.compiled_frame import CompiledFrame as cf
except ImportError:
    class cf:
        tracker_frame = _segment_packs = lqg_command = None
for obj, attr, key in [
        (trk.SaddleTracker, "step", "tracker.step"),
        (trk.SaddleTracker, "_set_rate", " _set_rate (the grid point's models)"),
        (trk.SaddleTracker, "_interval", "  _interval (nodes, midpoint check)"),
        (trk.SaddleTracker, "predict_to", " predict_to (Python path)"),
        (trk.LinearKalman, "update", " update (Python path)"),
        (cf, "tracker_frame", " tracker_frame (glue + C)"),
        (cf, "_segment_packs", "  _segment_packs"),
        (trk.DiscreteModel, "_transition_now", "   node transitions"),
        (trk.DiscreteModel, "_noise_now", "   node noise"),
        (TC, "_law", "law"),
        (TC, "_lqg", " _lqg (gain per 2 % of e)"),
        (ctlmod, "lqr_gain_undelayed", "  DARE (lqr_gain_undelayed)"),
        (cf, "lqg_command", " lqg_command (glue + C)"),
        (trk.LinearKalman, "propagate", " propagate (Python path)"),
        (sre.ValveChipStrainRateEstimator, "advance", "e_model.advance"),
        (sre.ValveChipStrainRateEstimator, "_recentre", " _recentre"),
        (TC, "_follow_gap", "_follow_gap"),
        (TC, "_write_outputs", "_write_outputs")]:
    wrap(obj, attr, key)
comp = TC(*rec["init"][0], **rec["init"][1])
wrap(comp.sup, "step", "supervisor")
total = 0.0
for i, (t_k, u, du, t) in enumerate(rec["frames"]):
    if i == 1:
        spent.clear()
        calls.clear()
        total = 0.0
    comp.t = t
    comp.du[:] = du
    c0 = time.process_time()
    comp.sample(t_k, u.copy())
    total += time.process_time() - c0
n = len(rec["frames"]) - 1
print(json.dumps({"root": sys.argv[2], "frames_1_on_ms": 1e3 * total / n,
                  "ms_per_frame": {k: round(1e3 * v / n, 4) for k, v in spent.items()}, "calls": calls,
                  "load": os.getloadavg()}))

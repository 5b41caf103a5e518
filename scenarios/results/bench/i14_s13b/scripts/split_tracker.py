"""Where the tracker's frame goes: process_time of its wrapped pieces over a replay of the main
job's controller inputs (record.py of i14_s9c), frames 1 on; nested pieces include their
children (a wrapper adds ~1 us per call).

    python split_tracker.py RECORDING.pkl ROOT   # -> one JSON line
"""
import json
import os
import pickle
import sys
import time

sys.path.insert(0, sys.argv[2])
rec = pickle.load(open(sys.argv[1], "rb"))["controller"]
import components.control.controller as ctlmod  # noqa: E402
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


for obj, attr, key in [
        (trk.SaddleTracker, "step", "tracker.step"),
        (trk.SaddleTracker, "_set_rate", " _set_rate"),
        (trk.SaddleTracker, "_models_at", "  _models_at"),
        (trk.LinearKalman, "predict", " predict (x and y)"),
        (trk.DiscreteModel, "_transition", "  _transition (cached)"),
        (trk.DiscreteModel, "_noise", "  _noise (cached)"),
        (trk.LinearKalman, "nis", " nis"),
        (trk.LinearKalman, "update", " update"),
        (trk.SaddleTracker, "_check_lost", " _check_lost"),
        (ctlmod.TrackerController, "_segments", "controller._segments")]:
    wrap(obj, attr, key)
comp = ctlmod.TrackerController(*rec["init"][0], **rec["init"][1])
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

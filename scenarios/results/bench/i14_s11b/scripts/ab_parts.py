"""CPU per frame of the controller and of its parts, variants interleaved in ONE process on a
recording of session 9's record.py (the main job's controller inputs, replayed open loop).

Each variant's `components` package is imported in turn (sys.modules purged, its root first on
sys.path); whole replays of the 781 frames then alternate A B A B .. (REPEATS each, fresh
instances), each part timed by a wrapper (time.process_time around the call).  The first
frame (the e model's operating point and Jacobian, ~85 ms) is reported apart.

    python ab_parts.py RECORDING.pkl REPEATS NAME=ROOT [NAME=ROOT ...]   # -> one JSON line
"""
import json
import os
import pickle
import sys
import time

rec = pickle.load(open(sys.argv[1], "rb"))["controller"]
repeats = int(sys.argv[2])
variants = [a.split("=", 1) for a in sys.argv[3:]]
roots = [r for _, r in variants]


def load(root):
    for name in [m for m in sys.modules if m == "components" or m.startswith("components.")]:
        del sys.modules[name]
    sys.path[:] = [root] + [p for p in sys.path if p not in roots]
    from components.control.controller import TrackerController
    return TrackerController


classes = {name: load(root) for name, root in variants}


def replay(cls):
    spent = {}

    def timed(obj, attr, key):
        f = getattr(obj, attr)

        def w(*a, **k):
            c0 = time.process_time()
            try:
                return f(*a, **k)
            finally:
                spent[key] = spent.get(key, 0.0) + time.process_time() - c0
        setattr(obj, attr, w)

    comp = cls(*rec["init"][0], **rec["init"][1])
    timed(comp.e_model, "advance", "e_estimate")
    timed(comp.tracker, "step", "tracker")
    timed(comp, "_law", "law")
    timed(comp.sup, "step", "supervisor")
    timed(comp, "_write_outputs", "outputs")
    total, first = 0.0, 0.0
    for i, (t_k, u, du, t) in enumerate(rec["frames"]):
        comp.t = t
        comp.du[:] = du
        c0 = time.process_time()
        comp.sample(t_k, u.copy())
        dt = time.process_time() - c0
        if i == 0:
            first = dt
            spent.clear()
        else:
            total += dt
    n = len(rec["frames"]) - 1
    return {"first_frame_ms": 1e3 * first, "frames_1_on_ms": 1e3 * total / n,
            **{k: 1e3 * v / n for k, v in spent.items()}}


rows = {name: [] for name in classes}
for rep in range(repeats):
    order = list(classes) if rep % 2 == 0 else list(reversed(classes))
    for name in order:
        rows[name].append(replay(classes[name]))
print(json.dumps({"frames": len(rec["frames"]), "per_frame_ms": rows, "roots": dict(variants),
                  "load": os.getloadavg()}))

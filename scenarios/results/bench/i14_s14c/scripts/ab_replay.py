"""The controller's CPU over a replay of the main job's recorded controller inputs (record.py of
i14_s9c), trees alternated (A B, B A, ...): per tree and repeat, the set-up CPU (constructing the
TrackerController: commissioning parsed, e model started), the first frame (the e model's
Jacobian), the CPU per frame of frames 1..N-1, and within it the tracker's step, the law and the
e estimate (process_time around each call; the wrappers add ~1 us a call).

    python ab_replay.py RECORDING.pkl REPEATS NAME=ROOT [NAME=ROOT ...]   # -> one JSON line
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
    c0 = time.process_time()
    comp = cls(*rec["init"][0], **rec["init"][1])
    setup = time.process_time() - c0
    parts = {"tracker": 0.0, "law": 0.0, "e estimate": 0.0}

    def timed(name, f):
        def g(*a):
            c = time.process_time()
            r = f(*a)
            parts[name] += time.process_time() - c
            return r
        return g
    comp.tracker.step = timed("tracker", comp.tracker.step)
    comp._law = timed("law", comp._law)
    comp.e_model.advance = timed("e estimate", comp.e_model.advance)
    total = first = 0.0
    for i, (t_k, u, du, t) in enumerate(rec["frames"]):
        comp.t = t
        comp.du[:] = du
        c0 = time.process_time()
        comp.sample(t_k, u.copy())
        dt = time.process_time() - c0
        if i == 0:
            first = dt
            parts = dict.fromkeys(parts, 0.0)
        else:
            total += dt
    n = len(rec["frames"]) - 1
    return {"setup_ms": 1e3 * setup, "first_frame_ms": 1e3 * first, "frame_ms": 1e3 * total / n,
            **{k + "_ms_per_frame": 1e3 * v / n for k, v in parts.items()}}


rows = {name: [] for name in classes}
w0 = time.time()
for rep in range(repeats):
    for name in (list(classes) if rep % 2 == 0 else list(reversed(classes))):
        rows[name].append(replay(classes[name]))
print(json.dumps({"frames": len(rec["frames"]), "rows": rows, "roots": dict(variants),
                  "load": os.getloadavg(), "wall_s": time.time() - w0}))

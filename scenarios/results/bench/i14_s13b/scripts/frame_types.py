"""The controller's CPU per frame split by what the frame had to build, over a replay of the main
job's recorded controller inputs (record.py of i14_s9c), trees alternated (A B, B A, ...):

* tracker: a frame that built a node interval (nodes, midpoint check, their discretisations), one
  that built a grid point of a known interval (interpolated models and their lerps), one on a
  known grid point;
* law: LQG on a new 2 % key of e (the DARE and its design), LQG on a known key, robust law;
* e estimate: a frame that re-centres the valve-chip model, a plain frame.

process_time around each call (the wrappers add ~1 us a call); frame 0 (the e model's start) left
out.  Output: one JSON line with, per tree and repeat, count, mean us and ms per frame of each kind.

    python frame_types.py RECORDING.pkl REPEATS NAME=ROOT [NAME=ROOT ...]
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
    comp = cls(*rec["init"][0], **rec["init"][1])
    tr, law, step, advance = comp.tracker, comp._law, comp.tracker.step, comp.e_model.advance
    acc = {}

    def add(kind, dt):
        acc.setdefault(kind, []).append(dt)

    def timed_law(t, e):
        n0 = len(comp._lqg_cache)
        c0 = time.process_time()
        r = law(t, e)
        dt = time.process_time() - c0
        add("law: robust" if comp._robust_in_control(e) else
            ("law: LQG, new key (DARE)" if len(comp._lqg_cache) != n0 else "law: LQG, known key"), dt)
        return r

    def timed_step(*args):
        i0, m0 = len(tr._intervals), len(tr._models)     # what the step built (a store restart counts as new)
        c0 = time.process_time()
        r = step(*args)
        dt = time.process_time() - c0
        i1, m1 = len(tr._intervals), len(tr._models)
        add("tracker: new node interval" if i1 != i0 else
            ("tracker: new grid point" if m1 != m0 else "tracker: known grid point"), dt)
        return r

    def timed_advance(t):
        n0 = comp.e_model.recentred
        c0 = time.process_time()
        r = advance(t)
        dt = time.process_time() - c0
        add("e estimate: re-centre" if comp.e_model.recentred != n0 else "e estimate: plain", dt)
        return r
    comp._law, tr.step, comp.e_model.advance = timed_law, timed_step, timed_advance
    total = 0.0
    for i, (t_k, u, du, t) in enumerate(rec["frames"]):
        comp.t = t
        comp.du[:] = du
        c0 = time.process_time()
        comp.sample(t_k, u.copy())
        if i == 0:
            acc.clear()
        else:
            total += time.process_time() - c0
    n = len(rec["frames"]) - 1
    return {"frame_ms": 1e3 * total / n,
            **{k: {"n": len(v), "mean_us": 1e6 * sum(v) / len(v), "ms_per_frame": 1e3 * sum(v) / n}
               for k, v in sorted(acc.items())}}


rows = {name: [] for name in classes}
for rep in range(repeats):
    for name in (list(classes) if rep % 2 == 0 else list(reversed(classes))):
        rows[name].append(replay(classes[name]))
print(json.dumps({"frames": len(rec["frames"]), "rows": rows, "roots": dict(variants), "load": os.getloadavg()}))

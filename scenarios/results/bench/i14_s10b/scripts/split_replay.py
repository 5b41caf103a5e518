"""CPU per frame of the controller's parts on a recording of record.py (no profiler): the
whole sample, and inside it the e estimate, the tracker step, the law, the supervisor and the
output packing, each timed by a wrapper (time.process_time around the call).

    python split_replay.py RECORDING.pkl [REPEATS] [ROOT]

ROOT: the tree whose `components` is imported (first on sys.path); default the installed one.
"""
import json
import os
import pickle
import sys
import time

if len(sys.argv) > 3:
    sys.path.insert(0, sys.argv[3])
from components.control.controller import TrackerController  # noqa: E402

rec = pickle.load(open(sys.argv[1], "rb"))["controller"]
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
spent = {}


def timed(obj, name, key):
    f = getattr(obj, name)

    def w(*a, **k):
        c0 = time.process_time()
        try:
            return f(*a, **k)
        finally:
            spent[key] = spent.get(key, 0.0) + time.process_time() - c0
    setattr(obj, name, w)


rows = []
for rep in range(repeats):
    spent.clear()
    comp = TrackerController(*rec["init"][0], **rec["init"][1])
    if comp.e_model is not None:
        timed(comp.e_model, "advance", "e_estimate")
    timed(comp.tracker, "step", "tracker")
    timed(comp, "_law", "law")
    timed(comp.sup, "step", "supervisor")
    timed(comp, "_write_outputs", "outputs")
    total = 0.0
    for t_k, u, du, t in rec["frames"]:
        comp.t = t
        comp.du[:] = du
        c0 = time.process_time()
        comp.sample(t_k, u.copy())
        total += time.process_time() - c0
    n = len(rec["frames"])
    rows.append({"total_ms": 1e3 * total / n, **{k: 1e3 * v / n for k, v in spent.items()}})
import components  # noqa: E402

print(json.dumps({"components": components.__path__[0], "frames": n, "per_frame_ms": rows, "load": os.getloadavg()}))

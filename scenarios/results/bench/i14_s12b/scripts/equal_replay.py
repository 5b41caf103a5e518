"""The compiled frame against the Python frame on a recording of session 9's record.py (the main
job's controller inputs, replayed open loop): the largest difference of every output over the
frames, relative to the output's range, and the first frame where any output differs.

    python equal_replay.py RECORDING.pkl   # -> one JSON line
"""
import json
import pickle
import sys

import numpy as np

from components.control.controller import TrackerController

rec = pickle.load(open(sys.argv[1], "rb"))["controller"]


def replay(compiled):
    comp = TrackerController(*rec["init"][0], **rec["init"][1])
    if not compiled:
        comp.tracker.frame = None
    assert (comp.tracker.frame is not None) == compiled
    ys = []
    for t_k, u, du, t in rec["frames"]:
        comp.t = t
        comp.du[:] = du
        comp.sample(t_k, u.copy())
        ys.append(comp.y.copy())
    return np.array(ys), comp.output_names()


yc, names = replay(True)
yp, _ = replay(False)
diff = np.abs(yc - yp)
span = np.maximum(np.ptp(yp, axis=0), 1e-300)
rows = {n: float(d.max() / s) for n, d, s in zip(names, diff.T, span) if d.max() > 0}
first = int(np.argmax(diff.max(axis=1) > 0)) if diff.max() > 0 else None
print(json.dumps({"frames": len(yp), "outputs_differing_rel_range": rows, "first_differing_frame": first,
                  "bitwise_equal": bool(diff.max() == 0)}))

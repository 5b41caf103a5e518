"""How a difference between two trees' controllers grows along the replay (record.py of i14_s9c,
open loop): the largest |difference| of delta, x_est and xs_est in windows of 60 frames (1 s),
with the window's mean e.  (The replayed controller's commands enter its own predictor and filter
as known inputs, but the recorded measurements come from the recorded loop, so a difference is
fed back through the controller's model alone: at e T near 0.5 the saddle amplifies it.)

    python replay_growth.py RECORDING.pkl ROOT_A ROOT_B   # -> one JSON line
"""
import json
import pickle
import sys

import numpy as np

rec = pickle.load(open(sys.argv[1], "rb"))["controller"]
roots = sys.argv[2:4]


def outputs(root):
    for name in [m for m in sys.modules if m == "components" or m.startswith("components.")]:
        del sys.modules[name]
    sys.path[:] = [root] + [p for p in sys.path if p not in roots]
    from components.control.controller import TrackerController
    comp = TrackerController(*rec["init"][0], **rec["init"][1])
    rows = []
    for t_k, u, du, t in rec["frames"]:
        comp.t = t
        comp.du[:] = du
        comp.sample(t_k, u.copy())
        rows.append(np.array(comp.y, float))
    return np.array(rows), comp.output_names()


(a, names), (b, _) = (outputs(r) for r in roots)
e = a[:, names.index("strain_rate_est")]
out = []
for i in range(0, len(a), 60):
    w = slice(i, i + 60)
    out.append({"frames": [i, min(i + 60, len(a)) - 1], "e_mean": float(e[w].mean()),
                **{k: float(np.abs(a[w, names.index(k)] - b[w, names.index(k)]).max()) for k in ("delta", "x_est", "xs_est")}})
print(json.dumps({"roots": roots, "windows": out}))

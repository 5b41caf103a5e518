"""Two trees' controllers on the main job's recorded controller inputs (record.py of i14_s9c,
open loop): per output, the largest difference over the frames (absolute, and relative to the
output's largest magnitude), split at the frame where the robust law takes over (the robust
recursion is not a stable open-loop filter, so a difference there grows: s13-b's README), the
first frame where a discrete output (phase, lost, tracking, saturated, level) differs and the
largest differences before it, and whether the outputs are bitwise equal.

    python replay_diff.py RECORDING.pkl ROOT_A ROOT_B   # -> one JSON line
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
    rows, robust = [], []
    for t_k, u, du, t in rec["frames"]:
        comp.t = t
        comp.du[:] = du
        comp.sample(t_k, u.copy())
        rows.append(np.array(comp.y, float))
        robust.append(comp._robust_in_control(max(comp.e_used, comp.p.strain_rate_min)))
    return np.array(rows), np.array(robust), comp.output_names()


(a, rob, names), (b, _, _) = (outputs(r) for r in roots)
first_robust = int(np.argmax(rob)) if rob.any() else len(rob)
discrete = [names.index(k) for k in ("phase", "lost", "tracking", "saturated", "level")]
flips = np.flatnonzero((a[:, discrete] != b[:, discrete]).any(axis=1))
first_flip = int(flips[0]) if len(flips) else len(a)
out = {"frames": len(a), "bitwise_equal": bool(np.array_equal(a.view(np.int64), b.view(np.int64))),
       "first_robust_frame": first_robust, "first_discrete_difference": first_flip, "outputs": {}}
for j, name in enumerate(names):
    scale = float(np.abs(a[:, j]).max()) or 1.0
    d = np.abs(a[:, j] - b[:, j])
    if d.max() > 0:
        out["outputs"][name] = {"scale": scale,
                                "max_abs_before_robust": float(d[:first_robust].max(initial=0.0)),
                                "max_rel_before_robust": float(d[:first_robust].max(initial=0.0) / scale),
                                "max_abs_robust": float(d[first_robust:].max(initial=0.0)),
                                "max_abs_before_discrete_difference": float(d[:first_flip].max(initial=0.0)),
                                "first_frame": int(np.argmax(d > 0))}
print(json.dumps(out))

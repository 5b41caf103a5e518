"""Are two trees' controllers equal on the main job's recorded controller inputs (record.py of
i14_s9c, open loop)?  Each tree's `components` is imported in turn; every output of every frame
is compared bit for bit, and the sha256 of all outputs is printed per tree.

    python equal_replay.py RECORDING.pkl ROOT_A ROOT_B   # -> one JSON line
"""
import hashlib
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
    return np.array(rows)


a, b = (outputs(r) for r in roots)
diff = np.argwhere(a.view(np.int64) != b.view(np.int64))
print(json.dumps({"frames": len(a), "outputs": a.shape[1], "bitwise_equal": bool(len(diff) == 0),
                  "first_difference": diff[0].tolist() if len(diff) else None,
                  "sha256": {r: hashlib.sha256(x.tobytes()).hexdigest() for r, x in zip(roots, (a, b))}}))

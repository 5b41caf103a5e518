"""How a round-off difference grows in the open-loop replay of the controller (record.py's
recording): the before and after variants on the same inputs, against the before variant with
ONE input (x_meas of frame K) moved by one ulp.  If both grow alike, the replay amplifies
round-off (the filter and law run without the plant they would move, so the loop they form
is not the closed loop the law was designed for) and the after variant's difference is round-off.
The bump is REL x |x_meas| (default one ulp).

    python roundoff_growth.py BEFORE_ROOT AFTER_ROOT RECORDING.pkl [K] [REL]
"""
import json
import pickle
import sys

import numpy as np

before_root, after_root, rec_path = sys.argv[1:4]
K = int(sys.argv[4]) if len(sys.argv) > 4 else 228
REL = float(sys.argv[5]) if len(sys.argv) > 5 else 0.0
rec = pickle.load(open(rec_path, "rb"))["controller"]


def load(root):
    for name in [m for m in sys.modules if m == "components" or m.startswith("components.")]:
        del sys.modules[name]
    sys.path[:] = [root] + [p for p in sys.path if p not in (before_root, after_root)]
    from components.control.controller import TrackerController
    return TrackerController


def replay(cls, bump=False):
    c = cls(*rec["init"][0], **rec["init"][1])
    out = []
    for k, (t_k, u, du, t) in enumerate(rec["frames"]):
        u = u.copy()
        if bump and k == K:
            u[0] = u[0] * (1.0 + REL) if REL else np.nextafter(u[0], np.inf)
        c.t = t
        c.du[:] = du
        c.sample(t_k, u)
        out.append(c.y.copy())
    return np.array(out), c.output_names()


before = load(before_root)
a, names = replay(before)
a_bumped, _ = replay(before, bump=True)
b, _ = replay(load(after_root))
j = names.index("delta")
frames = sorted({K, K + 10, 300, 400, 500, 550, 600, 620, 650, 680, 700, 720, 740, 780})
scale = np.abs(a[:, j]).max()
first_after = int(np.argmax(np.abs(a - b).max(axis=1) > 0))
print(json.dumps({
    "recording": rec_path, "frames": len(a), "bumped_frame": K, "bump_rel": REL,
    "first_frame_after_differs": first_after,
    "delta_scale_V": float(scale),
    "abs_delta_diff_after_vs_before": {k: float(abs(a[k, j] - b[k, j])) for k in frames},
    "abs_delta_diff_one_ulp_vs_before": {k: float(abs(a[k, j] - a_bumped[k, j])) for k in frames},
    "max_rel_diff_any_output_frames_below_600": float(
        (np.abs(a[:600] - b[:600]).max(axis=0) / np.where(np.abs(a).max(axis=0) > 0, np.abs(a).max(axis=0), 1)).max()),
}))

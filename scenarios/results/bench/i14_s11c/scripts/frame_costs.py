"""CPU per camera frame of the main job's recorded inputs (i14_s9c/scripts/record.py), before /
after, interleaved in one process (blocks of BLOCK frames alternating, the order flipped every
block and repeat), split by the frame's path: "window" (analysed in the window around the last
centre) or "full" (the whole ROI: pre-scan, and the analysis when it fires).  Both variants see
the same inputs and draw the same noise, so their measurements must agree to round-off: the
largest difference of x_meas, y_meas, D_meas, a_meas, b_meas over the frames is written too.

    python frame_costs.py BEFORE_ROOT AFTER_ROOT RECORDING.pkl OUT.json [REPEATS] [BLOCK]
"""
import json
import os
import pickle
import sys
import time

import numpy as np

before_root, after_root, rec_path, out_path = sys.argv[1:5]
repeats = int(sys.argv[5]) if len(sys.argv) > 5 else 3
block = int(sys.argv[6]) if len(sys.argv) > 6 else 20
with open(rec_path, "rb") as fh:
    rec = pickle.load(fh)["camera"]
KEYS = ("x_meas", "y_meas", "D_meas", "a_meas", "b_meas")


def load(root):
    for name in [m for m in sys.modules if m == "components" or m.startswith("components.")]:
        del sys.modules[name]
    sys.path[:] = [root] + [p for p in sys.path if p not in (before_root, after_root)]
    from components.camera.camera import Camera
    return Camera


classes = {"before": load(before_root), "after": load(after_root)}
args, kwargs = rec["init"]
frames = rec["frames"]
cpu = {v: np.zeros((repeats, len(frames))) for v in classes}
kind = {v: [] for v in classes}
meas = {v: [] for v in classes}
for rep in range(repeats):
    cams = {v: cls(*args, **kwargs) for v, cls in classes.items()}
    for k0 in range(0, len(frames), block):
        order = list(cams.items()) if (k0 // block + rep) % 2 == 0 else list(reversed(cams.items()))
        for v, cam in order:
            for k in range(k0, min(k0 + block, len(frames))):
                t_k, u, du, t = frames[k]
                windowed = cam.last_measurement is not None and cam.last_measurement.found
                cam.t = t
                cam.du[:] = du
                c0 = time.process_time()
                cam.sample(t_k, u.copy())
                cpu[v][rep, k] = time.process_time() - c0
                m = cam.queue.popleft()[2]
                if rep == 0:
                    kind[v].append("window" if windowed else "full")
                    meas[v].append([np.nan] * len(KEYS) if m is None else [m[key] for key in KEYS])
a, b = np.array(meas["before"]), np.array(meas["after"])
scale = np.nanmax(np.abs(a), axis=0)
diff = np.nanmax(np.abs(a - b), axis=0) / scale
res = {"frames": len(frames), "repeats": repeats, "block": block, "load_end": os.getloadavg(),
       "same_kinds": kind["before"] == kind["after"], "same_found": bool(np.array_equal(np.isnan(a), np.isnan(b))),
       "found": int(np.isfinite(a[:, 0]).sum()),
       "max_rel_diff": dict(zip(KEYS, map(float, diff))), "kind": kind["before"],
       "cpu_ms": {v: (1e3 * c).tolist() for v, c in cpu.items()}}
for v in classes:
    for kd in ("window", "full"):
        sel = np.array(kind["before"]) == kd
        res[f"{v}_{kd}_ms_per_frame_per_repeat"] = (1e3 * cpu[v][:, sel].mean(axis=1)).tolist()
    res[f"{v}_ms_per_frame_per_repeat"] = (1e3 * cpu[v].mean(axis=1)).tolist()
with open(out_path, "w") as fh:
    json.dump(res, fh)
print(json.dumps({k: v for k, v in res.items() if k not in ("kind", "cpu_ms")}))

"""(Session 9's ab_replay.py, with the differences split: over frames 0..599, where the open-loop
replay does not amplify round-off (i14_s10b README), per output over all frames, and the e
estimate's output over all frames.)

Per-frame CPU of the controller and the camera, before / after, interleaved in ONE process,
on the main job's recorded inputs (record.py), replayed open loop: both variants see the same
inputs, so their outputs must agree to round-off (the largest difference is printed).

The `components` package of each variant is imported in turn (sys.modules purged, its root first
on sys.path); blocks of BLOCK frames then alternate between the variants, REPEATS times over
the whole recording (fresh instances each time).

    python ab_replay.py BEFORE_ROOT AFTER_ROOT RECORDING.pkl WHICH [REPEATS] [BLOCK]
    WHICH: controller | camera
"""
import json
import os
import pickle
import sys
import time

import numpy as np

before_root, after_root, rec_path, which = sys.argv[1:5]
repeats = int(sys.argv[5]) if len(sys.argv) > 5 else 3
block = int(sys.argv[6]) if len(sys.argv) > 6 else 20
with open(rec_path, "rb") as fh:
    rec = pickle.load(fh)[which]


def load(root):
    for name in [m for m in sys.modules if m == "components" or m.startswith("components.")]:
        del sys.modules[name]
    sys.path[:] = [root] + [p for p in sys.path if p not in (before_root, after_root)]
    if which == "controller":
        from components.control.controller import TrackerController as cls
    else:
        from components.camera.camera import Camera as cls
    return cls


classes = {v: load(r) for v, r in (("before", before_root), ("after", after_root))}
args, kwargs = rec["init"]
frames = rec["frames"]


def outputs(comp):
    if which == "controller":
        return comp.y.copy()
    meas = comp.queue.popleft()[2]
    keys = ("x_meas", "y_meas", "D_meas", "D_abs", "a_meas", "b_meas", "angle_meas")
    return np.array([np.nan] * len(keys) if meas is None else [meas[k] for k in keys])


cpu = {v: [] for v in classes}
ys = {v: [] for v in classes}
for rep in range(repeats):
    comps = {v: cls(*args, **kwargs) for v, cls in classes.items()}
    spent = {v: 0.0 for v in classes}
    out = {v: [] for v in classes}
    for k0 in range(0, len(frames), block):
        for v, comp in (comps.items() if (k0 // block + rep) % 2 == 0 else reversed(comps.items())):
            for t_k, u, du, t in frames[k0:k0 + block]:
                comp.t = t
                comp.du[:] = du
                c0 = time.process_time()
                comp.sample(t_k, u.copy())
                spent[v] += time.process_time() - c0
                out[v].append(outputs(comp))
    for v in classes:
        cpu[v].append(1e3 * spent[v] / len(frames))
        ys[v] = np.array(out[v])
a, b = ys["before"], ys["after"]
both = np.isfinite(a) & np.isfinite(b)
scale = np.nanmax(np.abs(a), axis=0)
diff = np.where(both, np.abs(a - b), 0.0).max(axis=0) / np.where(scale > 0, scale, 1.0)
early = np.where(both[:600], np.abs(a - b)[:600], 0.0).max(axis=0) / np.where(scale > 0, scale, 1.0)
extra = {"max_rel_diff_frames_0_599": float(early.max())}
if which == "controller":
    names = classes["after"].output_names()
    k = names.index("strain_rate_est")
    extra["strain_rate_est_max_rel_diff_all_frames"] = float(diff[k])
    extra["per_output_0_599"] = {n: float(early[i]) for i, n in enumerate(names) if early[i] > 0}
if which == "camera":     # the noise realisations differ where the ROI is drawn binned: compare statistics
    truth = np.array([[u[0], u[1]] for _, u, _, _ in frames] * 1)
    for v in classes:
        y = ys[v]
        ok = np.isfinite(y[:, 0])
        extra[v] = {"found": int(ok.sum()),
                    "rms_x_minus_input_um": float(1e6 * np.sqrt(np.mean((y[ok, 0] - truth[ok, 0]) ** 2))),
                    "rms_y_minus_input_um": float(1e6 * np.sqrt(np.mean((y[ok, 1] - truth[ok, 1]) ** 2))),
                    "mean_D_meas": float(np.mean(y[ok, 2]))}
print(json.dumps({"which": which, **extra, "recording": os.path.basename(rec_path), "frames": len(frames),
                  "cpu_ms_per_frame_before": cpu["before"], "cpu_ms_per_frame_after": cpu["after"],
                  "ratio_per_repeat": [x / y for x, y in zip(cpu["before"], cpu["after"])],
                  "same_nan_pattern": bool(np.array_equal(np.isnan(a), np.isnan(b))),
                  "max_rel_diff_over_outputs": float(diff.max()),
                  "load": os.getloadavg()}))

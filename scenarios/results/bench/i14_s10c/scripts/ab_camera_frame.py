"""Per-frame cost of the camera (ideal, render) before / after, interleaved in ONE process: the
`components` package of each variant is imported in turn (sys.modules purged, its root first on
sys.path) and a Camera of each built; the cameras keep their own modules, so blocks of frames
then alternate between the variants.  Main job set-up: bench_60fps, 256 x 240 ROI, fluorescent,
40x, a 5 um cell (D = 0.03) held near the centre with a slow drift (as in a hold).

A second set of cameras sees the cell out of view (x + 300 um: every frame is a cell-free
frame analysed on the whole ROI, the main job's frames before the cell arrives).

    python ab_camera_frame.py BEFORE_ROOT AFTER_ROOT [FRAMES_PER_BLOCK] [BLOCKS]
"""
import json
import os
import sys
import time

import numpy as np

before_root, after_root = sys.argv[1], sys.argv[2]
n = int(sys.argv[3]) if len(sys.argv) > 3 else 100
blocks = int(sys.argv[4]) if len(sys.argv) > 4 else 4


def load(root):
    for name in [m for m in sys.modules if m == "components" or m.startswith("components.")]:
        del sys.modules[name]
    sys.path[:] = [root] + [p for p in sys.path if p not in (before_root, after_root)]
    from components.camera.camera import Camera
    from components.camera.noise_model import axes_for
    return Camera, axes_for


cams = {}
for variant, root in (("before", before_root), ("after", after_root)):
    Camera, axes_for = load(root)
    for fidelity in ("ideal", "render", "render_out_of_view"):
        cams[(variant, fidelity)] = Camera("camera", camera="bench_60fps", fidelity=fidelity[:6].rstrip("_"), seed=2,
                                           roi_width=256, roi_height=240)
a, b = axes_for(0.03, 5e-6)
k_next = {key: 0 for key in cams}


def frames(cam, key, count):
    k0 = k_next[key]
    for k in range(k0, k0 + count):
        x, y = 1e-6 * np.sin(0.1 * k) + (300e-6 if key[1] == "render_out_of_view" else 0.0), 0.5e-6 * np.cos(0.07 * k)
        cam.set_inputs({"x": x, "y": y, "a": a, "b": b, "angle": 0.0, "vx": 6e-6 * np.cos(0.1 * k), "vy": 0.0})
        cam.sample(k * cam.sample_period, cam.u.copy())
        cam.queue.popleft()
    k_next[key] = k0 + count


for key, cam in cams.items():      # warm-up: first frame analyses the full ROI
    frames(cam, key, 5)
times = {key: [] for key in cams}
cpu = {key: [] for key in cams}
for blk in range(blocks):          # the order of the variants alternates from block to block
    for key, cam in (cams.items() if blk % 2 == 0 else reversed(cams.items())):
        t0, c0 = time.perf_counter(), time.process_time()
        frames(cam, key, n)
        times[key].append(1e3 * (time.perf_counter() - t0) / n)
        cpu[key].append(1e3 * (time.process_time() - c0) / n)
for (variant, fidelity), ms in times.items():
    print(json.dumps({"variant": variant, "fidelity": fidelity, "wall_ms_per_frame_blocks": ms,
                      "cpu_ms_per_frame_blocks": cpu[(variant, fidelity)],
                      "cpu_ms_per_frame_median": float(np.median(cpu[(variant, fidelity)])),
                      "wall_ms_per_frame_median": float(np.median(ms)), "frames_per_block": n,
                      "load": os.getloadavg()}))
for fidelity in ("ideal", "render", "render_out_of_view"):
    ratio = [b_ / a_ for b_, a_ in zip(cpu[("before", fidelity)], cpu[("after", fidelity)])]
    print(json.dumps({"fidelity": fidelity, "cpu_before_over_after_per_block": ratio,
                      "median_ratio": float(np.median(ratio))}))

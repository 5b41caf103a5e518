"""CPU per rendered frame (main-job camera: bench_60fps, 256 x 240, fluorescent, 40x) with the
cell out of view (not found: the whole ROI is digitised and analysed every frame) and in view
(found: the window around the last centre).  50 frames each.

    python empty_frames.py
"""
import json
import time

from components.camera.camera import Camera
from components.camera.noise_model import axes_for

a, b = axes_for(0.03, 5e-6)
cam = Camera("camera", camera="bench_60fps", fidelity="render", seed=2, roi_width=256, roi_height=240)
k = 0
for label, x in (("out_of_view", 300e-6), ("in_view", 0.0), ("out_of_view", 300e-6), ("in_view", 0.0)):
    c0 = time.process_time()
    found = 0
    for _ in range(50):
        cam.set_inputs({"x": x, "y": 0.0, "a": a, "b": b, "angle": 0.0})
        cam.sample(k * cam.sample_period, cam.u.copy())
        found += cam.queue.popleft()[2] is not None
        k += 1
    print(json.dumps({"cell": label, "cpu_ms_per_frame": 1e3 * (time.process_time() - c0) / 50, "found": found}))

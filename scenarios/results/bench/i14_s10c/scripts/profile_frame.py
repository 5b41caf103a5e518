"""cProfile of the rendered camera's frames with the cell in the analysis window (main job
set-up: bench_60fps, 256 x 240 ROI, fluorescent, 40x, a 5 um cell, D = 0.03, slow drift).

    python profile_frame.py [FRAMES] [contrast]
"""
import cProfile
import pstats
import sys
import time

import numpy as np

from components.camera.camera import Camera
from components.camera.noise_model import axes_for

n = int(sys.argv[1]) if len(sys.argv) > 1 else 300
contrast = sys.argv[2] if len(sys.argv) > 2 else "fluorescent"
cam = Camera("camera", camera="bench_60fps", fidelity="render", seed=2, roi_width=256, roi_height=240,
             contrast=contrast)
a, b = axes_for(0.03, 5e-6)


def frames(k0, count):
    for k in range(k0, k0 + count):
        x, y = 1e-6 * np.sin(0.1 * k), 0.5e-6 * np.cos(0.07 * k)
        cam.set_inputs({"x": x, "y": y, "a": a, "b": b, "angle": 0.0, "vx": 6e-6 * np.cos(0.1 * k), "vy": 0.0})
        cam.sample(k * cam.sample_period, cam.u.copy())
        cam.queue.popleft()


frames(0, 5)
c0 = time.process_time()
frames(5, n)
print(f"{1e3 * (time.process_time() - c0) / n:.3f} ms CPU per frame (unprofiled)")
pr = cProfile.Profile()
pr.enable()
frames(5 + n, n)
pr.disable()
pstats.Stats(pr).sort_stats("cumtime").print_stats(40)

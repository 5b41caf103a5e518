"""cProfile of the rendered camera's frame (the main job's set-up: bench_60fps, 256 x 240 ROI,
fluorescent, 40x): a cell held near the centre with a small drift, N frames."""
import cProfile
import pstats
import sys
import time

import numpy as np

from components.camera.camera import Camera
from components.camera.noise_model import axes_for

n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
fidelity = sys.argv[2] if len(sys.argv) > 2 else "render"
a, b = axes_for(0.03, 5e-6)
cam = Camera("camera", camera="bench_60fps", fidelity=fidelity, seed=2, roi_width=256, roi_height=240)
rng = np.random.default_rng(0)


def frames(k0, n):
    for k in range(k0, k0 + n):
        x, y = 1e-6 * np.sin(0.1 * k), 0.5e-6 * np.cos(0.07 * k)
        cam.set_inputs({"x": x, "y": y, "a": a, "b": b, "angle": 0.0, "vx": 1e-6, "vy": 0.0})
        cam.sample(k * cam.sample_period, cam.u.copy())
        cam.queue.popleft()


frames(0, 5)
t0 = time.perf_counter()
frames(5, n)
print(f"{fidelity}: {1e3 * (time.perf_counter() - t0) / n:.3f} ms per frame (unprofiled)")
pr = cProfile.Profile()
pr.enable()
frames(5 + n, n)
pr.disable()
st = pstats.Stats(pr); st.sort_stats("cumulative").print_stats(40)

"""CPU of the shot-noise draws of one analysis window of the main job (its 53 x 53 window around a
resting 5 um cell, D = 0.03, fluorescent, 40x, bench_60fps: means 10-220 e-), numpy's
Generator.poisson (PTRS above 10) against compiled_frame's table inversion, and of the whole
window (numpy: Renderer.digitise(Renderer.expected) against Renderer.window_frame), alternated
A B A B in one process, ROUNDS rounds of N calls each; one JSON line per round with the load.

    python sampler_costs.py [ROUNDS] [N]
"""
import json
import os
import sys
import time

import numpy as np

from components.camera import compiled_frame
from components.camera.camera import Camera
from components.camera.noise_model import axes_for
from components.camera.render import CellState

rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
n = int(sys.argv[2]) if len(sys.argv) > 2 else 300
cam = Camera("camera", camera="bench_60fps", fidelity="render", seed=2, roi_width=256, roi_height=240)
r = cam.renderer
a, b = axes_for(0.03, 5e-6)
cell = CellState(1e-7, 2e-7, 0.0, a, b, 0.0, 6e-6, 0.0)
win = (slice(94, 147), slice(102, 155))
E = r.expected(cell, win)
lib = compiled_frame.library()
rng = np.random.default_rng(1)
variants = {"numpy_poisson": lambda: rng.poisson(E), "compiled_poisson": lambda: compiled_frame.poisson(lib, rng, E),
            "numpy_window": lambda: r.digitise(r.expected(cell, win), rng),
            "compiled_window": lambda: r.window_frame(cell, win, rng)}
for f in variants.values():
    f()
for rnd in range(rounds):
    out = {"round": rnd, "pixels": int(E.size), "mean_range": [float(E.min()), float(E.max())]}
    names = list(variants) if rnd % 2 == 0 else list(reversed(variants))
    for name in names:
        c0, w0 = time.process_time(), time.perf_counter()
        for _ in range(n):
            variants[name]()
        out[name + "_cpu_us"] = 1e6 * (time.process_time() - c0) / n
        out[name + "_wall_us"] = 1e6 * (time.perf_counter() - w0) / n
    out["load"] = os.getloadavg()[0]
    print(json.dumps(out), flush=True)

"""The window's shot-noise draws with a cold cache: numpy's Generator.poisson against
compiled_frame's tables on the main job's window means (as sampler_costs.py), each call after
streaming through a BUFFER_MB buffer (what the rest of a master step does to the caches between two
frames), alternated in one process; one JSON line per round, CPU per call (the buffer pass timed
apart and subtracted).

    python cold_cache.py [ROUNDS] [N] [BUFFER_MB]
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

rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 4
n = int(sys.argv[2]) if len(sys.argv) > 2 else 200
mb = float(sys.argv[3]) if len(sys.argv) > 3 else 8.0
cam = Camera("camera", camera="bench_60fps", fidelity="render", seed=2, roi_width=256, roi_height=240)
r = cam.renderer
a, b = axes_for(0.03, 5e-6)
E = r.expected(CellState(1e-7, 2e-7, 0.0, a, b, 0.0), (slice(94, 147), slice(102, 155)))
lib = compiled_frame.library()
rng = np.random.default_rng(1)
buf = np.ones(int(mb * 2 ** 20 / 8))
variants = {"numpy": lambda: rng.poisson(E), "compiled": lambda: compiled_frame.poisson(lib, rng, E),
            "none": lambda: None}
for rnd in range(rounds):
    out = {"round": rnd, "buffer_mb": mb}
    for name in (list(variants) if rnd % 2 == 0 else list(reversed(variants))):
        f, total = variants[name], 0.0
        for _ in range(n):
            buf += 1.0                      # evicts the caches
            c0 = time.process_time()
            f()
            total += time.process_time() - c0
        out[name + "_cpu_us"] = 1e6 * total / n
    out["load"] = os.getloadavg()[0]
    print(json.dumps(out), flush=True)

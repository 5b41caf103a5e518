"""CPU of one rendered cell-free frame of the main job's camera (bench_60fps, 256 x 240 ROI,
fluorescent), the cell 300 um out of view: Camera.sample as the session-13 code runs it (not
drawn) against the work it no longer does (the session-12 path: Renderer.draw_binned of the
cell-free frame and Prescan.fires on its sums, timed on their own), blocks of N frames
alternated, ROUNDS times.  python cell_free_frame.py N ROUNDS"""
import json
import os
import sys
import time

from components.camera.camera import Camera, Prescan
from components.camera.noise_model import axes_for

n, rounds = int(sys.argv[1]), int(sys.argv[2])
a, b = axes_for(0.05, 7.5e-6)
cam = Camera("camera", camera="bench_60fps", fidelity="render", seed=2, roi_width=256, roi_height=240)
cam.set_inputs({"x": 300e-6, "y": 0.0, "a": a, "b": b, "angle": 0.0})
r = cam.renderer


def sample():
    for k in range(n):
        cam.sample(k * cam.sample_period, cam.u.copy())
        cam.queue.clear()


def removed():
    for _ in range(n):
        sums, _pixels = r.draw_binned(None, cam.rng, Prescan.BIN)
        cam.prescan.fires(sums)


for rd in range(rounds):
    for name, f in ((("sample, not drawn", sample), ("bin sums + pre-scan", removed)) if rd % 2 == 0 else
                    (("bin sums + pre-scan", removed), ("sample, not drawn", sample))):
        c0 = time.process_time()
        f()
        us = 1e6 * (time.process_time() - c0) / n
        print(json.dumps({"round": rd, "part": name, "us_per_frame": round(us, 1), "load": os.getloadavg()[0]}), flush=True)

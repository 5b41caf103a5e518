"""The rendered camera's signed D minus the true D for a held, nearly undeformed cell, camera
only: the main job's camera (bench_60fps, 256 x 240 ROI, fluorescent, 40x / 0.6, gain
correction on, windowed analysis) images a known ellipse (R = 5 um, D along x) held at the ROI
centre (x, y uniform in +-0.15 um; or at ``--y0`` with ``--y-jitter``, the main job's held position; velocity 0), N frames per
(D, camera seed).  The camera seed fixes the 256-frame background (drawn first from it), so
an offset shared by every frame of one seed is the background's fixed pattern; the mean over
seeds is the estimator's bias.  ``--bg-frames`` changes the number of background frames (the
mechanism: the fixed pattern scales as 1 / sqrt(N_bg)).

    python s10c_d_offset.py OUT.jsonl --D 1e-4 1e-3 1e-2 --seeds 2 3 4 5 6 7 --frames 1250 [--bg-frames 256]
        [--y0 0.43e-6 --y-jitter 0.52e-6]     # the main job's held position (x 0, y 0.43 +- 0.3 um)
"""
import argparse
import json
import os
import time

import numpy as np

from components.camera.camera import Camera
from components.camera.noise_model import axes_for

ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--D", type=float, nargs="+", default=[1e-4, 1e-3, 1e-2])
ap.add_argument("--seeds", type=int, nargs="+", default=[2, 3, 4, 5, 6, 7])
ap.add_argument("--frames", type=int, default=1250)
ap.add_argument("--bg-frames", type=int, default=256)
ap.add_argument("--R", type=float, default=5e-6)
ap.add_argument("--y0", type=float, default=0.0, help="held centre y (m); the main job's 0.43 um")
ap.add_argument("--y-jitter", type=float, default=0.15e-6, help="half-width of the uniform y jitter (m)")
args = ap.parse_args()

with open(args.out, "a") as fh:
    for seed in args.seeds:
        cam = Camera("camera", camera="bench_60fps", fidelity="render", seed=seed, roi_width=256,
                     roi_height=240, background_frames=args.bg_frames)
        jitter = np.random.default_rng(1000 + seed)
        for D in args.D:
            a, b = axes_for(D, args.R)
            err, found = [], 0
            c0 = time.process_time()
            for k in range(args.frames):
                x = jitter.uniform(-0.15e-6, 0.15e-6)
                y = args.y0 + jitter.uniform(-args.y_jitter, args.y_jitter)
                cam.set_inputs({"x": x, "y": y, "a": a, "b": b, "angle": 0.0, "vx": 0.0, "vy": 0.0})
                cam.sample(k * cam.sample_period, cam.u.copy())
                m = cam.queue.popleft()[2]
                if m is not None:
                    found += 1
                    err.append(m["D_meas"] - D)
            err = np.array(err)
            row = {"seed": seed, "D": D, "R": args.R, "bg_frames": args.bg_frames, "y0": args.y0, "y_jitter": args.y_jitter, "frames": args.frames,
                   "found": found, "mean_err": float(err.mean()), "se": float(err.std(ddof=1) / np.sqrt(err.size)),
                   "sigma": float(err.std(ddof=1)), "cpu_s": time.process_time() - c0, "load": os.getloadavg()}
            print(json.dumps(row), flush=True)
            fh.write(json.dumps(row) + "\n")

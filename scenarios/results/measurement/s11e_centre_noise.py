"""Per-frame centre noise of the camera at the 60 fps hold against its Cramer-Rao bound (issue 16, s11-e).

A still cell (no motion) imaged by the device's camera (bench_60fps, zeiss_40x_0.6, 256 x 240 ROI,
2 ms exposure, render mode, the camera's 256-frame background): at each of N_POS random sub-pixel
positions near the ROI centre, N_FRAMES frames with fresh noise; each frame analysed as the camera
does (the contour centre, image_analysis.analyse in the window around the hint) and by the
least-squares fit of the image model (components.camera.centre_fit, started at the contour's centre,
shape = the contour's with its radius gain-corrected, as camera.py passes it).  Per axis: the bias
(mean - truth) and the standard deviation at each position, pooled; the Cramer-Rao bound
(centre_fit.centre_cramer_rao, with the 8-bit ADC and without) at each position.
Usage (repository root): python scenarios/results/measurement/s11e_centre_noise.py [N_FRAMES N_POS SEED]
Writes s11e_centre_noise.jsonl (one row per contrast, radius, D) beside this file.
"""
import json
import math
import sys
from pathlib import Path

import numpy as np

from components.camera import noise_model
from components.camera.camera import make_renderer, window_half_width
from components.camera.centre_fit import CentreFitter, centre_cramer_rao
from components.camera.image_analysis import analyse
from components.camera.render import CellState
from components.camera.noise_model import axes_for

n_frames, n_pos, seed = (int(v) for v in (sys.argv[1:4] if len(sys.argv) > 3 else (200, 6, 1)))
out = Path(__file__).with_name("s11e_centre_noise.jsonl")
rows = []
for contrast in ("fluorescent", "brightfield"):
    r = make_renderer("zeiss_40x_0.6", "bench_60fps", contrast, roi=(256, 240))
    r.cached_map = True
    cg = noise_model.ContourGain(noise_model.load(noise_model.noise_key("zeiss_40x_0.6", "bench_60fps", contrast)))
    rng = np.random.default_rng(seed)
    bg = r.background_frame(rng, 256)
    fitter = CentreFitter(r)
    for R, D in ((3e-6, 0.0), (5e-6, 0.0), (5e-6, 0.1), (7e-6, 0.0)):
        a, b = axes_for(D, R)
        res = {k: [] for k in ("cx", "cy", "fx", "fy")}
        bias = {k: [] for k in res}
        crb, crb_noadc = [], []
        for _ in range(n_pos):
            x, y = rng.uniform(-0.5, 0.5, 2) * r.p + np.array([3.1e-6, -2.3e-6])
            cell = CellState(x, y, 0.0, a, b, 0.0)
            col, row = r.to_pixel(x, y)
            c = centre_cramer_rao(r, cell)
            c0 = centre_cramer_rao(r, cell, adc=False)
            crb.append((c["sigma_x"], c["sigma_y"]))
            crb_noadc.append((c0["sigma_x"], c0["sigma_y"]))
            e = {k: [] for k in res}
            for _ in range(n_frames):
                frame = r.render(cell, rng)
                hw = window_half_width(a / r.p, 0.0, r.objective.psf_sigma / r.p, 2.0)
                m = analyse(frame, bg, polarity=r.polarity, psf_sigma_px=r.objective.psf_sigma / r.p,
                            hint=(col, row), search_window=hw)
                if not m.found:
                    continue
                Rt = cg.true_radius(math.sqrt(m.a * m.b) * r.p)
                am, bm = axes_for(m.D, Rt)
                f = fitter.fit(frame, bg, m.x, m.y, am, bm, -m.angle)
                if f is None:
                    continue
                e["cx"].append((m.x - col) * r.p)
                e["cy"].append(-(m.y - row) * r.p)
                e["fx"].append((f.col - col) * r.p)
                e["fy"].append(-(f.row - row) * r.p)
            for k in res:
                v = np.array(e[k])
                res[k].append(float(v.std(ddof=1)))
                bias[k].append(float(v.mean()))
        row_ = {"contrast": contrast, "R_um": R * 1e6, "D": D, "n_frames": n_frames, "n_pos": n_pos, "seed": seed,
                "crb_x_nm": 1e9 * float(np.sqrt(np.mean(np.square([c[0] for c in crb])))),
                "crb_y_nm": 1e9 * float(np.sqrt(np.mean(np.square([c[1] for c in crb])))),
                "crb_noadc_x_nm": 1e9 * float(np.sqrt(np.mean(np.square([c[0] for c in crb_noadc])))),
                "crb_noadc_y_nm": 1e9 * float(np.sqrt(np.mean(np.square([c[1] for c in crb_noadc])))),
                **{f"sigma_{k}_nm": 1e9 * float(np.sqrt(np.mean(np.square(res[k])))) for k in res},
                **{f"bias_{k}_nm_max": 1e9 * float(np.max(np.abs(bias[k]))) for k in bias},
                **{f"bias_{k}_nm_se": 1e9 * float(np.sqrt(np.mean(np.square(res[k]))) / math.sqrt(n_frames)) for k in bias}}
        rows.append(row_)
        print(json.dumps(row_), flush=True)
out.write_text("".join(json.dumps(x) + "\n" for x in rows))

"""Why the analysis window reads the radius slightly differently from the full 256 x 240 ROI:
the edge level is B0 + l (P - B0) with B0 the median of the analysed pixels, and the cell is
~11 % of the 51 x 51 window against 0.5 % of the ROI.  On the same frames: the window's minus
the full frame's radius (px) and edge level, and the median difference alone times (1 - l)
(l = 1/2), which should reproduce the level difference if the median is the mechanism.

    python window_median.py [N]
"""
import json
import math
import sys

import numpy as np

from components.camera.camera import make_renderer, window_half_width
from components.camera.image_analysis import analyse, analysis_window
from components.camera.noise_model import axes_for
from components.camera.render import CellState

n = int(sys.argv[1]) if len(sys.argv) > 1 else 60
for contrast, R in (("brightfield", 7e-6), ("fluorescent", 5e-6)):
    r = make_renderer("zeiss_40x_0.6", "bench_60fps", contrast, roi=(256, 240))
    rng = np.random.default_rng(7)
    bg = r.background_frame(rng, 256)
    a, b = axes_for(0.05, R)
    psf = r.objective.psf_sigma / r.p
    rows = []
    for _ in range(n):
        x, y = rng.uniform(-1, 1) * r.p, rng.uniform(-1, 1) * r.p
        frame = r.render(CellState(x, y, 0, a, b, 0.1), rng)
        f = analyse(frame, bg, polarity=r.polarity, psf_sigma_px=psf)
        col, row = r.to_pixel(x, y)
        h = window_half_width(f.a, 1.5, psf, 2.0)
        hint = (col - 1.5, row)
        w = analyse(frame, bg, polarity=r.polarity, psf_sigma_px=psf, hint=hint, search_window=h)
        g = r.polarity * (frame.astype(float) - bg)
        dmed = np.median(g[analysis_window(g.shape, hint, h)][::2, ::2]) - np.median(g[::2, ::2])
        rows.append((math.sqrt(w.a * w.b) - math.sqrt(f.a * f.b), w.level - f.level, 0.5 * dmed))
    d = np.array(rows)
    print(json.dumps({"contrast": contrast, "R_um": R * 1e6, "frames": n, "window_half_width_px": h,
                      "radius_window_minus_full_px": float(d[:, 0].mean()),
                      "radius_diff_se_px": float(d[:, 0].std() / math.sqrt(n)),
                      "level_window_minus_full": float(d[:, 1].mean()),
                      "half_median_difference": float(d[:, 2].mean())}), flush=True)

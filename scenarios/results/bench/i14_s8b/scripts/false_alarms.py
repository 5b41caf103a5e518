"""False detections of the render mode's full-ROI analysis on cell-free frames (the main job's
camera: bench_60fps, 256 x 240, 40x; both contrasts): N frames each, one 256-frame background.

    python false_alarms.py N
"""
import json
import sys

import numpy as np

from components.camera.camera import make_renderer
from components.camera.image_analysis import analyse

n = int(sys.argv[1]) if len(sys.argv) > 1 else 300
for contrast in ("fluorescent", "brightfield"):
    r = make_renderer("zeiss_40x_0.6", "bench_60fps", contrast, roi=(256, 240))
    rng = np.random.default_rng(5)
    bg = r.background_frame(rng, 256)
    psf = r.objective.psf_sigma / r.p
    found, snr_max = 0, []
    for _ in range(n):
        m = analyse(r.render(None, rng), bg, polarity=r.polarity, psf_sigma_px=psf)
        found += bool(m.found)
        snr_max.append(m.snr)
    print(json.dumps({"contrast": contrast, "frames": n, "found": found,
                      "largest_peak_over_floor_snr": float(np.max(snr_max)), "min_snr_floor": 10.0}), flush=True)

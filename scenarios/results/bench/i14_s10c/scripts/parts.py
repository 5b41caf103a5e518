"""CPU per part of a rendered frame with the cell in the window (main job set-up as
profile_frame.py), unprofiled, each part timed over the same frames.

    python parts.py [FRAMES]
"""
import sys
import time

import numpy as np

from components.camera.camera import Camera
from components.camera.image_analysis import analyse, analysis_window
from components.camera.noise_model import axes_for
from components.camera.render import CellState
from components.camera.optics import blur, bin_pixels
from components.camera.render import ellipse_stain

n = int(sys.argv[1]) if len(sys.argv) > 1 else 300
cam = Camera("camera", camera="bench_60fps", fidelity="render", seed=2, roi_width=256, roi_height=240)
r = cam.renderer
print("cached_map", r.cached_map)
a, b = axes_for(0.03, 5e-6)
cells = [CellState(1e-6 * np.sin(0.1 * k), 0.5e-6 * np.cos(0.07 * k), 0.0, a, b, 0.0, 6e-6 * np.cos(0.1 * k), 0.0)
         for k in range(n)]
col, row = r.to_pixel(0.0, 0.0)
win = analysis_window((240, 256), (col, row), 25)
T = {}


def timed(name, f):
    c0 = time.perf_counter()
    out = [f(c) for c in cells]
    T[name] = 1e3 * (time.perf_counter() - c0) / n
    return out


Es = timed("expected(window)", lambda c: r.expected(c, win))
timed("  cell_map", lambda c: r.cell_map(c))
rho, L, r0, r1, c0, c1 = r._patch(cells[0])
s = r.supersample
h = r.p / s
xs = r.to_object(c0 - 0.5 + (np.arange((c1 - c0) * s) + 0.5) / s, 0)[0]
ys = r.to_object(0, r0 - 0.5 + (np.arange((r1 - r0) * s) + 0.5) / s)[1]
Cs = timed("    stain", lambda c: ellipse_stain((xs - c.x)[None, :], (ys - c.y)[:, None], c.a, c.b, c.angle, h))
Bs = [blur(C, h, r.objective.psf_sigma, 0.0, (c.vx * r.exposure, 0)) for C, c in zip(Cs, cells)]
timed("    blur", lambda c: blur(Cs[0], h, r.objective.psf_sigma, 0.0, (c.vx * r.exposure, 0)))
timed("    bin", lambda c: bin_pixels(Bs[0], s))
rng = np.random.default_rng(0)
Fs = timed("digitise(window)", lambda c: r.digitise(Es[0], rng))
timed("  poisson", lambda c: rng.poisson(Es[0]))
timed("  normal", lambda c: rng.normal(0.0, 20.0, Es[0].shape))
frame = np.zeros((240, 256), np.uint16)
frame[win] = Fs[0]
timed("analyse(hint)", lambda c: analyse(frame, cam.background, polarity=1, psf_sigma_px=r.objective.psf_sigma / r.p,
                                          hint=(col, row), search_window=25))
print("patch", r1 - r0, c1 - c0, "supersampled", Cs[0].shape, "window", Es[0].shape, "exposure", r.exposure,
      "E range", float(Es[0].min()), float(Es[0].max()))
for k_, v in T.items():
    print(f"{k_:20s} {v:.3f} ms")

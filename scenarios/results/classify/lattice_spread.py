"""The pixel-lattice error of the shape estimators (scenarios/results/classify.md section 2).

A rigid cell (R = 5 um, D along x) at N random sub-pixel positions, bench 60 fps camera,
40x / 0.6, 64 x 64 ROI: the signed D error of the noise-free expected frame (in DN, not rounded,
as components.camera.noise_model.LatticeError) - the lattice error - and of noisy frames (a
fresh 256-frame background every 50 frames) - the per-frame sigma - for each analysis variant.

``python scenarios/results/classify/lattice_spread.py CONTRAST N D``
"""
import sys
import time

import numpy as np

from components.camera.camera import make_renderer
from components.camera.image_analysis import analyse
from components.camera.noise_model import axes_for
from components.camera.render import CellState

VARIANTS = [("contour, 1 px filter (old default)", dict(sigma_denoise=1.0)),
            ("contour, 1.5 px filter", dict(sigma_denoise=1.5)),
            ("contour, 2 px filter (new default)", dict(sigma_denoise=2.0)),
            ("contour, 2.5 px filter", dict(sigma_denoise=2.5)),
            ("contour, 3 px filter", dict(sigma_denoise=3.0)),
            ("intensity moments, margin 2 px", dict(method="moments", moment_margin=2)),
            ("intensity moments, margin 4 px", dict(method="moments", moment_margin=4))]


def main(contrast: str, n: int, D: float) -> None:
    r = make_renderer("zeiss_40x_0.6", "bench_60fps", contrast, roi=(64, 64))
    sn = r.sensor
    dn = lambda E: np.clip(np.clip(E, 0, sn.full_well) / sn.gain + sn.offset, 0, 2 ** sn.bits - 1)  # noqa: E731
    bg0 = dn(r.expected(None))
    a, b = axes_for(D, 5e-6)
    psf = r.objective.psf_sigma / r.p
    pos = np.random.default_rng(1).uniform(-1, 1, (n, 2)) * r.p
    print(f"| {contrast}, D = {D:g}, {n} positions | lattice mean | lattice spread | noisy mean | per-frame sigma |")
    print("|---|---|---|---|---|")
    for name, kw in VARIANTS:
        t0 = time.time()
        lat = [analyse(dn(r.expected(CellState(x, y, 0, a, b))), bg0, polarity=r.polarity,
                       psf_sigma_px=psf, **kw).D_x - D for x, y in pos]
        rng, noisy = np.random.default_rng(2), []
        for k, (x, y) in enumerate(pos):
            if k % 50 == 0:
                bg = r.background_frame(rng, 256)
            noisy.append(analyse(r.render(CellState(x, y, 0, a, b), rng), bg, polarity=r.polarity,
                                 psf_sigma_px=psf, **kw).D_x - D)
        lat, noisy = np.array(lat), np.array(noisy)
        print(f"| {name} | {np.nanmean(lat):+.2e} | {np.nanstd(lat):.2e} | {np.nanmean(noisy):+.2e} | "
              f"{np.nanstd(noisy):.2e} |  ({time.time() - t0:.0f} s)", flush=True)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), float(sys.argv[3]))

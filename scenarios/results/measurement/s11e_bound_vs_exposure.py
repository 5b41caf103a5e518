"""The centre's Cramer-Rao bound of the 60 fps camera against exposure, contrast and brightness (s11-e).

A 5 um cell of D 0.05 along x, in focus, at rest, at (3.1, -2.3) um in the 256 x 240 ROI
(zeiss_40x_0.6, bench_60fps): centre_fit.centre_cramer_rao with the 8-bit ADC and without, per
exposure and contrast, and for a 16x brighter fluorescent cell at 2 ms.
Usage (repository root): python scenarios/results/measurement/s11e_bound_vs_exposure.py
"""
from components.camera.camera import make_renderer
from components.camera.centre_fit import centre_cramer_rao
from components.camera.noise_model import axes_for
from components.camera.render import CellState

a, b = axes_for(0.05, 5e-6)
cell = CellState(3.1e-6, -2.3e-6, 0.0, a, b, 0.0)
cases = [(c, te, None) for c in ("fluorescent", "brightfield") for te in (1e-3, 2e-3, 4e-3, 8e-3, 16e-3)]
cases.append(("fluorescent", 2e-3, {"phi_cell": 16 * 2.6e17}))
for contrast, te, scene in cases:
    r = make_renderer("zeiss_40x_0.6", "bench_60fps", contrast, exposure=te, roi=(256, 240), scene=scene)
    r.cached_map = True
    q, q0 = centre_cramer_rao(r, cell), centre_cramer_rao(r, cell, adc=False)
    print(f"{contrast} {te * 1e3:g} ms{' 16x brighter' if scene else ''}: bound x {q['sigma_x'] * 1e9:.1f} y "
          f"{q['sigma_y'] * 1e9:.1f} nm (no ADC {q0['sigma_x'] * 1e9:.1f} / {q0['sigma_y'] * 1e9:.1f})")

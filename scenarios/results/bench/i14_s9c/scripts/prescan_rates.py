"""False-alarm and miss rates of the render mode's whole-ROI pre-scan (camera.Prescan) on the
main job's camera (bench_60fps, 256 x 240, 40x).  Every frame is drawn binned, the pre-scan
decides, then the pixels of the SAME frame are made and analysed on the whole ROI (what the
camera did on every such frame before): a frame the analysis finds a cell on and the pre-scan
does not fire on is what the pre-scan changes.

* cell-free frames (both contrasts): analysis finds (false alarms), pre-scan fires, both;
* cells in view at random positions (fully inside), orientations and D in [0, 0.1]: radius
  3 / 3.5 / 5 um, in focus and 2 / 4 um defocused, both contrasts; and dim fluorescent cells
  (phi_cell x 0.05 .. 0.3) down to the analysis' own detection limit.  Per case: found by the
  analysis, found and missed by the pre-scan, the smallest pre-scan statistic (in sigma) of a
  found frame.

    python prescan_rates.py N_FREE N_CELL      # -> data/prescan_rates.jsonl
"""
import json
import math
import os
import sys

import numpy as np

from components.camera.camera import Prescan, _pair_sums, make_renderer
from components.camera.image_analysis import analyse
from components.camera.noise_model import axes_for
from components.camera.render import CellState

n_free, n_cell = int(sys.argv[1]), int(sys.argv[2])


def setup(contrast, phi_factor=1.0):
    scene = {"phi_cell": 2.6e17 * phi_factor} if phi_factor != 1.0 else None
    r = make_renderer("zeiss_40x_0.6", "bench_60fps", contrast, roi=(256, 240), scene=scene)
    rng = np.random.default_rng(11)
    return r, rng, r.background_frame(rng, 256), Prescan(r)


def run(r, rng, bg, ps, cells):
    psf = r.objective.psf_sigma / r.p
    found = fires = missed = 0
    z_min = math.inf
    for cell in cells:
        sums, pixels = r.draw_binned(r.expected(cell), rng, Prescan.BIN)
        z = float((_pair_sums(ps.polarity * (sums - ps.expected)) / (ps.threshold / Prescan.SIGMA)).max())
        fire = ps.fires(sums)
        m = analyse(pixels(), bg, polarity=r.polarity, psf_sigma_px=psf)
        found += m.found
        fires += fire
        missed += m.found and not fire
        if m.found:
            z_min = min(z_min, z)
    return {"frames": len(cells), "analysis_found": found, "prescan_fired": fires,
            "found_but_prescan_silent": missed, "smallest_prescan_sigma_when_found": z_min}


def cells_in_view(rng, R, dz, n):
    out = []
    for _ in range(n):
        D = rng.uniform(0.0, 0.1)
        a, b = axes_for(D, R)
        x, y = rng.uniform(-60e-6, 60e-6), rng.uniform(-55e-6, 55e-6)
        out.append(CellState(x, y, dz, a, b, rng.uniform(-math.pi / 2, math.pi / 2)))
    return out


def emit(rec):
    rec["load"] = os.getloadavg()
    print(json.dumps(rec), flush=True)


for contrast in ("fluorescent", "brightfield"):
    r, rng, bg, ps = setup(contrast)
    emit({"case": "cell_free", "contrast": contrast, **run(r, rng, bg, ps, [None] * n_free)})
    for R in (3e-6, 3.5e-6, 5e-6):
        for dz in (0.0, 2e-6, 4e-6):
            emit({"case": "in_view", "contrast": contrast, "R_um": R * 1e6, "dz_um": dz * 1e6,
                  **run(r, rng, bg, ps, cells_in_view(rng, R, dz, n_cell))})
for f in (0.3, 0.2, 0.15, 0.1, 0.05):
    r, rng, bg, ps = setup("fluorescent", f)
    emit({"case": "dim", "contrast": "fluorescent", "phi_cell_factor": f, "R_um": 5.0, "dz_um": 0.0,
          **run(r, rng, bg, ps, cells_in_view(rng, 5e-6, 0.0, n_cell))})

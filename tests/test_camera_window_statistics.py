"""The render mode's analysis window (components.camera.camera.window_half_width) measures what
the full frame measures (issue 14, speed): on the same frames, analysed in the window around a
centre one tracking step off and on the whole 256 x 240 ROI, the distributions of the centre and
the signed D agree within their standard errors, at several positions, cell sizes, contrasts and
defocus.  The radius does not, in brightfield: the edge level's background B0 is the median of
the analysed pixels, and the cell is ~11 % of the window against 0.5 % of the ROI
(scenarios/results/bench/i14_s8b/scripts/window_median.py: the median difference reproduces the
level difference; the radius moves by -0.008 px, 0.07 % of a 7 um cell, against a standard
error of 0.0006 px)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from components.camera.camera import make_renderer, window_half_width
from components.camera.image_analysis import analyse
from components.camera.noise_model import axes_for
from components.camera.render import CellState

N_FRAMES = 40
POSITIONS = [(0.0, 0.0), (40e-6, -20e-6), (-55e-6, 25e-6)]     # m from the ROI centre


def _measure(contrast, R, dz, seed):
    r = make_renderer("zeiss_40x_0.6", "bench_60fps", contrast, roi=(256, 240))
    rng = np.random.default_rng(seed)
    bg = r.background_frame(rng, 256)
    a, b = axes_for(0.05, R)
    kw = dict(polarity=r.polarity, psf_sigma_px=r.objective.psf_sigma / r.p)
    full, win = [], []
    for i, (x0, y0) in enumerate(POSITIONS):
        for _ in range(N_FRAMES):
            x, y = x0 + rng.uniform(-1, 1) * r.p, y0 + rng.uniform(-1, 1) * r.p
            frame = r.render(CellState(x, y, dz, a, b, rng.uniform(-0.3, 0.3)), rng)
            f = analyse(frame, bg, **kw)
            col, row = r.to_pixel(x, y)
            step = 1.5                                   # px: the last centre is one step behind
            h = window_half_width(f.a if f.found else a / r.p, step, kw["psf_sigma_px"], 2.0)
            w = analyse(frame, bg, hint=(col - step, row), search_window=h, **kw)
            assert f.found == w.found
            if f.found:
                full.append((i, f.x - col, f.y - row, f.D_x, math.sqrt(f.a * f.b)))
                win.append((i, w.x - col, w.y - row, w.D_x, math.sqrt(w.a * w.b)))
    return np.array(full), np.array(win)


CASES = [("fluorescent", 5e-6, 0.0), ("fluorescent", 3.5e-6, 0.0), ("brightfield", 7e-6, 0.0),
         ("brightfield", 5e-6, 2e-6), ("fluorescent", 5e-6, 1.5e-6)]


def _compare(full, win, k):
    """(mean of window - full, standard error of the full frame's mean, spread ratio) of
    quantity k, each position's mean removed from the spreads."""
    block = full[:, 0].astype(int)
    means = np.array([full[block == i, k].mean() for i in range(len(POSITIONS))])
    spread_f = np.std(full[:, k] - means[block])
    spread_w = np.std(win[:, k] - means[block])
    return float(np.mean(win[:, k] - full[:, k])), spread_f / math.sqrt(len(full)), spread_w / spread_f


@pytest.mark.slow      # ~10 s per case: 120 frames of 256 x 240 analysed twice
@pytest.mark.parametrize("contrast,R,dz", CASES)
def test_window_and_full_frame_measure_the_same_centre_and_D(contrast, R, dz):
    """Centre error x, y (px) and signed D: the mean of window minus full frame within one
    standard error of the full frame's mean, the spreads within 10 %; the radius within
    0.02 px (0.25 % of a 5 um cell's 8 px; see the module docstring)."""
    full, win = _measure(contrast, R, dz, seed=7)
    assert len(full) >= 0.9 * N_FRAMES * len(POSITIONS)
    for k, name in ((1, "x"), (2, "y"), (3, "D_x")):
        diff, se, ratio = _compare(full, win, k)
        assert abs(diff) < se, (name, diff, se)
        assert 0.9 < ratio < 1.1, (name, ratio)
    assert abs(_compare(full, win, 4)[0]) < 0.02


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the window's median includes the cell: brightfield radius "
                   "-0.008 px against a standard error of 0.0006 px (module docstring)")
def test_window_and_full_frame_measure_the_same_radius_in_brightfield():
    full, win = _measure("brightfield", 7e-6, 0.0, seed=7)
    diff, se, ratio = _compare(full, win, 4)
    assert abs(diff) < se and 0.9 < ratio < 1.1, (diff, se, ratio)

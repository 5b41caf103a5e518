"""The rendered camera's cached cell image (components.camera.render.CellProfile, issue 14 speed):
the spline of the cached pixel-integrated profile is as close to the converged image formation
(the direct map at 16x supersampling) as the direct 4x map is, the cache is reused only within
its boundary tolerance, and the frames and the analysis's estimates it gives have the direct
map's distribution (pixel mean / variance in the window; centre and signed D)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from components.camera.camera import Camera, make_renderer
from components.camera.image_analysis import analysis_window
from components.camera.noise_model import axes_for
from components.camera.render import CellState


def _pair(contrast):
    direct = make_renderer(contrast=contrast, roi=(256, 240))
    cached = make_renderer(contrast=contrast, roi=(256, 240))
    cached.cached_map = True
    return direct, cached


@pytest.mark.parametrize("contrast", ["fluorescent", "brightfield"])
def test_cached_map_as_close_to_the_converged_map_as_the_direct_one(contrast):
    direct, cached = _pair(contrast)
    ref = make_renderer(contrast=contrast, roi=(256, 240))
    ref.supersample = 16
    rng = np.random.default_rng(3)
    for k in range(4):
        a, b = axes_for(rng.uniform(0.0, 0.1), rng.uniform(3e-6, 7e-6))
        v = rng.uniform(-1, 1, 2) * 150e-6 * (k % 2)            # motion up to ~0.5 px per exposure
        cell = CellState(*rng.uniform(-1, 1, 2) * 1e-6, 2e-6 * (k == 2), a, b, rng.uniform(-3, 3), *v)
        cached._profile = None
        r0, c0, C = ref.cell_map_direct(cell)
        assert (r0, c0) == cached.cell_map(cell)[:2]
        err_direct = np.abs(direct.cell_map_direct(cell)[2] - C).max()
        err_cached = np.abs(cached.cell_map(cell)[2] - C).max()
        assert err_cached <= err_direct, (k, err_cached, err_direct)
        assert err_direct < 0.02                                # both a fraction of the stain's 1


def test_profile_reused_within_its_tolerance_and_rebuilt_beyond():
    _, r = _pair("fluorescent")
    a, b = axes_for(0.01, 5e-6)
    r.cell_map(CellState(0.0, 0.0, 0.0, a, b, 0.2))
    prof = r._profile
    moved = CellState(0.3 * r.p, -0.2 * r.p, 0.0, a, b, 0.2, 50e-6, 20e-6)
    C = r.cell_map(moved)[2]
    assert r._profile is prof                                  # position and motion: same profile
    r._profile = None
    assert np.array_equal(C, r.cell_map(moved)[2])             # a fresh profile gives the same map
    prof = r._profile
    r.cell_map(CellState(0.0, 0.0, 0.0, a + 0.5 * r.map_tolerance * r.p, b, 0.2))
    assert r._profile is prof                                  # shape within tolerance: kept
    r.cell_map(CellState(0.0, 0.0, 0.0, a + 2 * r.map_tolerance * r.p, b, 0.2))
    assert r._profile is not prof                              # beyond it: rebuilt


def test_window_pixels_have_the_direct_frames_mean_and_variance():
    direct, cached = _pair("fluorescent")
    a, b = axes_for(0.03, 5e-6)
    cell = CellState(0.37 * direct.p, -0.21 * direct.p, 0.0, a, b, 0.3, 20e-6, -10e-6)
    win = analysis_window((240, 256), direct.to_pixel(0.0, 0.0), 25)
    n = 200
    frames = [np.stack([r.digitise(r.expected(cell, win), np.random.default_rng(seed + i)).astype(float)
                        for i in range(n)]) for r, seed in ((direct, 0), (cached, 10_000))]
    m0, m1 = (f.mean(axis=0) for f in frames)
    v0, v1 = (f.var(axis=0, ddof=1) for f in frames)
    z = (m1 - m0) / np.sqrt((v0 + v1) / n)
    assert abs(float(np.mean(z ** 2)) - 1.0) < 0.1             # 2601 pixels: s.e. of mean z^2 ~0.03
    assert np.abs(z).max() < 5.0
    ratio = v1.sum() / v0.sum()
    assert abs(ratio - 1.0) < 0.02                             # pooled variance, s.e. ~0.003


@pytest.mark.slow      # ~2 x 400 frames through the camera
def test_centre_and_D_estimates_agree_in_distribution():
    a, b = axes_for(0.02, 5e-6)
    out = {}
    for cached in (False, True):
        cam = Camera("camera", camera="bench_60fps", fidelity="render", seed=4, roi_width=256, roi_height=240)
        cam.renderer.cached_map = cached
        jitter = np.random.default_rng(7)
        ex, ey, eD = [], [], []
        for k in range(400):
            x, y = jitter.uniform(-0.5e-6, 0.5e-6, 2)
            cam.set_inputs({"x": x, "y": y, "a": a, "b": b, "angle": 0.0, "vx": 0.0, "vy": 0.0})
            cam.sample(k * cam.sample_period, cam.u.copy())
            m = cam.queue.popleft()[2]
            ex.append(m["x_meas"] - x)
            ey.append(m["y_meas"] - y)
            eD.append(m["D_meas"] - (a - b) / (a + b))
        out[cached] = [np.array(e) for e in (ex, ey, eD)]
    for e0, e1 in zip(out[False], out[True]):
        se = math.hypot(e0.std(), e1.std()) / math.sqrt(e0.size)
        assert abs(e1.mean() - e0.mean()) < 3.5 * se
        assert 0.85 < e1.std() / e0.std() < 1.18             # F test at ~1 %, 400 frames each

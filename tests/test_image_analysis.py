"""Image analysis: the Halir-Flusser fit and the measurement pipeline against analytic truth.

Error bounds used below (derived, see components/camera/image_analysis.py):

* a closed boundary of N independent samples with radial rms error sigma_r around a circle
  of radius R gives sigma_D = sigma_r sqrt(2/N) / R, N = 2 pi R / p (one sample a pixel)
  (r = R (1 + D cos 2theta): D is the cos 2theta amplitude over R, whose least-squares
  standard error is sigma_r sqrt(2/N));
* pixel method: sigma_r = p / sqrt(12) (quantisation);
* contour method: linear interpolation of the pixel-integrated edge (a ramp one pixel wide)
  at the half level errs by at most max_d d (1/2 - d)/(1/2 + d) = 0.086 px, so sigma_r <= 0.086 px.
"""
import math

import numpy as np
import pytest

from components.camera.image_analysis import (analyse, conic_to_ellipse, ellipse_conic,
                                       fit_conic_halir_flusser)
from components.camera.optics import Objective
from components.camera.render import CellState, Renderer, SceneParams, SensorParams

R_CELL = 5e-6


def bright_renderer(**scene):
    """A well exposed, 12-bit, debris-free fluorescence renderer (40x / 0.6, 0.62 um px)."""
    sc = SceneParams(phi_cell=2.6e18, n_debris=0, **scene)
    return Renderer(objective=Objective(), exposure=5e-3, scene=sc,
                    sensor=SensorParams(width=96, height=96, bits=12, read_noise=5.0))


def sigma_D(sigma_r_px, R_px):
    N = 2 * math.pi * R_px
    return sigma_r_px * math.sqrt(2 / N) / R_px


@pytest.mark.parametrize("xc,yc,a,b,phi", [(0.0, 0.0, 7.0, 4.0, 0.6), (412.3, 377.9, 9.5, 9.1, -1.2),
                                           (-3.0, 250.0, 30.0, 2.0, 1.5)])
def test_halir_flusser_recovers_an_exact_conic_from_exact_points(xc, yc, a, b, phi):
    t = np.linspace(0, 2 * np.pi, 37, endpoint=False)
    x = xc + a * np.cos(t) * math.cos(phi) - b * np.sin(t) * math.sin(phi)
    y = yc + a * np.cos(t) * math.sin(phi) + b * np.sin(t) * math.cos(phi)
    P = fit_conic_halir_flusser(x, y)
    assert np.max(np.abs(P - ellipse_conic(xc, yc, a, b, phi))) < 1e-10
    xc2, yc2, a2, b2, phi2 = conic_to_ellipse(P)
    assert abs(xc2 - xc) < 1e-7 and abs(yc2 - yc) < 1e-7
    assert abs(a2 - a) < 1e-7 and abs(b2 - b) < 1e-7
    assert abs(math.sin(phi2 - phi)) < 1e-7


def test_halir_flusser_on_an_arc_and_with_noise_is_an_ellipse_near_the_truth():
    rng = np.random.default_rng(3)
    t = np.linspace(0, 1.2 * np.pi, 200)
    x = 50 + 8 * np.cos(t) + rng.normal(0, 0.01, t.size)
    y = 60 + 5 * np.sin(t) + rng.normal(0, 0.01, t.size)
    xc, yc, a, b, _ = conic_to_ellipse(fit_conic_halir_flusser(x, y))
    assert abs(a - 8) < 0.05 and abs(b - 5) < 0.05 and abs(xc - 50) < 0.05


@pytest.mark.parametrize("method,sigma_r,k,sd", [("contour", 0.086, 1.5, 2.0), ("pixel", 1 / math.sqrt(12), 2.5, 1.0)])
def test_a_rendered_circle_has_D_zero_within_the_pixel_limited_error(method, sigma_r, k, sd):
    """|D| < k sigma_D; k = 2.5 for the pixel method because the quantisation errors of a
    digital circle are correlated along the boundary (fewer independent samples than N);
    the pixel method (the thesis's route) with the thesis-like 1 px denoising."""
    r = bright_renderer()
    bg = r.background_frame(None)
    R_px = R_CELL / r.p
    bound = k * sigma_D(sigma_r, R_px)
    rng = np.random.default_rng(7)
    for _ in range(6):
        cell = CellState(*(rng.uniform(-1, 1, 2) * r.p), a=R_CELL, b=R_CELL)
        m = analyse(r.render(cell, None), bg, method=method, sigma_denoise=sd)
        assert m.found
        assert abs(m.D) < bound, (method, m.D, bound)


def test_an_ellipse_of_known_axes_is_recovered_to_the_stated_accuracy():
    """Contour method, noise-free: |dD| < 1.5 sigma_D (0.0032), axes within 0.1 px, angle 0.01 rad."""
    r = bright_renderer()
    bg = r.background_frame(None)
    a, b, phi = 6e-6, 4e-6, 0.5
    truth_D = (a - b) / (a + b)
    bound = 1.5 * sigma_D(0.086, math.sqrt(a * b) / r.p)
    for dx in (0.0, 0.31e-6, -0.17e-6):
        cell = CellState(dx, 0.4 * dx, a=a, b=b, angle=phi)
        m = analyse(r.render(cell, None), bg, psf_sigma_px=r.objective.psf_sigma / r.p)
        assert m.found
        assert abs(m.D - truth_D) < bound
        assert abs(m.a - a / r.p) < 0.1 and abs(m.b - b / r.p) < 0.1
        assert abs(-m.angle - phi) < 0.01            # rows run along -y
        x, y = r.to_object(m.x, m.y)
        assert abs(x - dx) < 0.02 * r.p and abs(y - 0.4 * dx) < 0.02 * r.p


def test_without_the_curvature_correction_the_blur_shrinks_D_as_predicted():
    """Half-level contour moves in by s^2 kappa/2: D drops from 0.2 to the predicted value."""
    r = bright_renderer()
    bg = r.background_frame(None)
    a, b, sd = 6e-6, 4e-6, 2.0
    m = analyse(r.render(CellState(0, 0, a=a, b=b), None), bg, sigma_denoise=sd, correct_curvature=False)
    s2 = sd ** 2 + (r.objective.psf_sigma / r.p) ** 2 + 1 / 12
    A, B = a / r.p, b / r.p
    Am, Bm = A - s2 * A / (2 * B * B), B - s2 * B / (2 * A * A)
    assert abs(m.D - (Am - Bm) / (Am + Bm)) < 5e-4
    assert m.D < 0.2 - 0.01


def swept_disk_D(R, L, tau, n=360):
    """Independent analytic calculation: the tau-level contour of a disk swept over L along x.

    The exposure fraction at (x, y) is |[x - w, x + w] & [-L/2, L/2]| / L, w = sqrt(R^2 - y^2);
    each ray's crossing is found by bisection and the contour fitted by Halir-Flusser.
    """
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    lo, hi = np.zeros(n), np.full(n, R + L)
    for _ in range(60):
        r = 0.5 * (lo + hi)
        x, y = r * np.cos(th), r * np.sin(th)
        w = np.sqrt(np.clip(R * R - y * y, 0, None))
        f = np.clip(np.minimum(x + w, L / 2) - np.maximum(x - w, -L / 2), 0, None) / L
        inside = f > tau
        lo, hi = np.where(inside, r, lo), np.where(inside, hi, r)
    _, _, a, b, _ = conic_to_ellipse(fit_conic_halir_flusser(r * np.cos(th), r * np.sin(th)))
    return (a - b) / (a + b)


def blurred_swept_edge_D(R, L, tau, sigma, n=720):
    """Local straight-edge model with blur: along the normal at angle theta the edge is a step
    smeared by a uniform of width W = L |cos(theta)| (the sweep) and a Gaussian sigma (optics,
    pixel, denoising), so the tau-level lies at the (1 - tau) quantile e(theta) of U + N:

        F(x) = (sigma / W) [G((x + W/2)/sigma) - G((x - W/2)/sigma)],  G(u) = u Phi(u) + phi(u);

    D = eps / (R + <e>), eps = the cos(2 theta) Fourier amplitude of e(theta).  sigma = 0
    gives e = delta |cos(theta)| and eps = 4 delta / (3 pi).
    """
    from scipy.stats import norm
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    W = np.maximum(L * np.abs(np.cos(th)), 1e-15)
    G = lambda u: u * norm.cdf(u) + norm.pdf(u)
    lo, hi = np.full(n, -L - 6 * sigma), np.full(n, L + 6 * sigma)
    for _ in range(80):
        x = 0.5 * (lo + hi)
        F = sigma / W * (G((x + W / 2) / sigma) - G((x - W / 2) / sigma))
        lo, hi = np.where(F < 1 - tau, x, lo), np.where(F < 1 - tau, hi, x)
    e = 0.5 * (lo + hi)
    eps = 2 * np.mean(e * np.cos(2 * th))
    return eps / (R + e.mean())


@pytest.mark.parametrize("level", [0.1, 0.25, 0.5])
def test_motion_blur_along_x_biases_D_by_the_analytic_amount(level):
    """A disk swept over L = v t_exp along x: at level tau, |x| = w(y) + L (1/2 - tau).

    Extent 2R + 2 delta, delta = L (1/2 - tau); tau -> 0 is the support 2R + L (the thesis's
    5.3 estimate D = L / (4R + L)).  The radial excess delta |cos(theta)| has a cos(2 theta)
    amplitude 4 delta / (3 pi), so to first order the ellipse fit gives
    D = (4 delta / 3 pi) / (R + 2 delta / pi), 8/(3 pi) = 0.85 of the extent ratio; at
    tau = 1/2 only the O(L^2 / R^2) flattening of the caps remains.  With the blur sigma of
    the optics and pixels the rendered D must match :func:`blurred_swept_edge_D`.
    """
    r = bright_renderer()
    bg = r.background_frame(None)
    L, sd = 3e-6, 0.5
    cell = CellState(0.1e-6, 0.0, a=R_CELL, b=R_CELL, vx=L / r.exposure)
    m = analyse(r.render(cell, None), bg, sigma_denoise=sd, edge_level=level, correct_curvature=False)
    delta = L * (0.5 - level)
    D_first = (4 * delta / (3 * math.pi)) / (R_CELL + 2 * delta / math.pi)
    assert abs(blurred_swept_edge_D(R_CELL, L, level, 1e-12) - D_first) < 2e-5   # sigma -> 0 limit
    sigma = math.sqrt(r.objective.psf_sigma ** 2 + (sd ** 2 + 1 / 12) * r.p ** 2)
    D_pred = blurred_swept_edge_D(R_CELL, L, level, sigma)
    assert m.found
    if level < 0.5:
        assert abs(m.D - D_pred) < 0.1 * abs(D_pred) + 2e-3, (m.D, D_pred, D_first)
    else:   # first order zero; the caps' O(L^2/R^2) flattening is left, far below L/(4R+L)
        assert 0 <= m.D < 0.2 * L / (4 * R_CELL + L)
    x, _ = r.to_object(m.x, m.y)
    assert abs(x - 0.1e-6) < 0.05 * r.p                       # centre = exposure midpoint


def test_empty_frames_and_edge_cases_are_not_found():
    r = bright_renderer()
    rng = np.random.default_rng(0)
    bg = r.background_frame(rng)
    assert not analyse(np.zeros((64, 64)), None).found
    assert not analyse(np.full((64, 64), 7.0), np.full((64, 64), 7.0)).found
    assert not analyse(np.zeros((4, 4)), None).found
    for _ in range(5):
        m = analyse(r.render(None, rng), bg)
        assert not m.found and m.status == "no_object"
    half = 48 * r.p                                    # ROI half-width
    for x in (half, half - 2e-6, -half + 3e-6, 3 * half):
        m = analyse(r.render(CellState(x, 0.0, a=R_CELL, b=R_CELL), rng), bg)
        assert not m.found and m.status in ("edge", "no_object"), (x, m.status)
    dim = Renderer(scene=SceneParams(phi_cell=2.6e15, n_debris=0), exposure=5e-3,
                   sensor=SensorParams(width=96, height=96, bits=12, read_noise=5.0))
    m = analyse(dim.render(CellState(0, 0, a=R_CELL, b=R_CELL), rng), dim.background_frame(rng))
    assert not m.found and m.status == "no_object"       # cell 100x too faint for 6 sigma


def test_nearest_selection_picks_the_object_near_the_guess():
    r = bright_renderer()
    bg = r.background_frame(None)
    f1 = r.expected(CellState(-12e-6, 0, a=6e-6, b=6e-6))
    f2 = r.expected(CellState(14e-6, 0, a=3e-6, b=3e-6)) - r.expected(None)
    frame = r.digitise(f1 + f2, None)
    big = analyse(frame, bg)
    near = analyse(frame, bg, select="nearest", guess=r.to_pixel(14e-6, 0))
    assert r.to_object(big.x, big.y)[0] < 0 < r.to_object(near.x, near.y)[0]


def test_windowed_analysis_matches_the_full_frame_and_a_far_hint_falls_back():
    """A hint (col, row) restricts the analysis to a window around it.  The window's background
    median and noise come from its own pixels, so the edge level differs slightly from the full
    frame's: the results must agree within the stated accuracy (|dD| < sigma_D of the 0.086 px
    contour error, centre within 0.02 px).  A hint far from the cell, or on a cell cut by the
    window, falls back to the full frame and gives exactly the full-frame measurement."""
    r = Renderer(objective=Objective(), exposure=5e-3, scene=SceneParams(phi_cell=2.6e18, n_debris=0),
                 sensor=SensorParams(width=256, height=160, bits=12, read_noise=5.0))
    rng = np.random.default_rng(11)
    bg = r.background_frame(rng)
    a, b = 6e-6, 4e-6
    bound = 0.5 * sigma_D(0.086, math.sqrt(a * b) / r.p)   # as before the /(2R) fix of sigma_D
    for _ in range(4):
        x, y = rng.uniform(-20e-6, 20e-6), rng.uniform(-10e-6, 10e-6)
        frame = r.render(CellState(x, y, a=a, b=b, angle=rng.uniform(-1.5, 1.5)), rng)
        kw = dict(psf_sigma_px=r.objective.psf_sigma / r.p, keep_boundary=True)
        full = analyse(frame, bg, **kw)
        assert full.found
        col, row = r.to_pixel(x, y)
        win = analyse(frame, bg, hint=(col + 2.3, row - 1.7), search_window=24, **kw)
        assert win.found
        assert abs(win.D - full.D) < bound, (win.D, full.D, bound)
        assert abs(win.x - full.x) < 0.02 and abs(win.y - full.y) < 0.02
        assert abs(win.a - full.a) < 0.05 and abs(win.b - full.b) < 0.05
        assert abs(math.sin(win.angle - full.angle)) < 0.01
        # the boundary is in frame coordinates
        assert abs(win.boundary[:, 0].mean() - full.boundary[:, 0].mean()) < 0.05
        assert abs(win.boundary[:, 1].mean() - full.boundary[:, 1].mean()) < 0.05
        # a window too small for the cell (touching its sides) and a hint far away: fallback
        for hint, sw in (((col, row), 8), ((col + 120 if col < 128 else col - 120, 5.0), 20),
                         ((1e6, -1e6), 24)):
            fb = analyse(frame, bg, hint=hint, search_window=sw, **kw)
            assert fb.found
            assert abs(fb.D - full.D) < 1e-9 and abs(fb.x - full.x) < 1e-9 and abs(fb.y - full.y) < 1e-9


def test_windowed_analysis_is_identical_when_the_window_is_the_full_frame():
    r = bright_renderer()
    bg = r.background_frame(None)
    frame = r.render(CellState(0.3e-6, -0.2e-6, a=6e-6, b=4e-6, angle=0.4), None)
    full = analyse(frame, bg)
    win = analyse(frame, bg, hint=(48.0, 48.0), search_window=200)
    assert win.found and full.found
    assert abs(win.D - full.D) < 1e-12 and abs(win.x - full.x) < 1e-12 and abs(win.y - full.y) < 1e-12


def test_a_hint_on_an_empty_frame_or_a_cell_at_the_edge_is_still_not_found():
    r = bright_renderer()
    rng = np.random.default_rng(5)
    bg = r.background_frame(rng)
    m = analyse(r.render(None, rng), bg, hint=(48.0, 48.0), search_window=20)
    assert not m.found and m.status == "no_object"
    half = 48 * r.p
    frame = r.render(CellState(half - 2e-6, 0.0, a=R_CELL, b=R_CELL), rng)
    col, row = r.to_pixel(half - 2e-6, 0.0)
    m = analyse(frame, bg, hint=(col, row), search_window=20)
    assert not m.found and m.status in ("edge", "no_object")


# ---- the signed estimator along the flow axes against rendered truth ---------------------------
def _signed_errors(contrast, D, n, seed):
    """Signed and unsigned D errors of n rendered frames (bench 60 fps camera, 40x/0.6): a cell of
    deformation D along x, random sub-pixel position, a fresh 256-frame background every 50
    frames (so that the background's fixed pattern, a per-cell offset, averages out)."""
    from components.camera.camera import make_renderer
    from components.camera.noise_model import axes_for
    r = make_renderer("zeiss_40x_0.6", "bench_60fps", contrast, roi=(64, 64))
    rng = np.random.default_rng(seed)
    a, b = axes_for(D, R_CELL)
    e, eu = [], []
    for k in range(n):
        if k % 50 == 0:
            bg = r.background_frame(rng, 256)
        m = analyse(r.render(CellState(*(rng.uniform(-1, 1, 2) * r.p), a=a, b=b), rng), bg,
                    polarity=r.polarity, psf_sigma_px=r.objective.psf_sigma / r.p)
        assert m.found
        e.append(m.D_x - D)
        eu.append(m.D - D)
    return np.array(e), np.array(eu)


@pytest.mark.parametrize("contrast", ["fluorescent", "brightfield"])
@pytest.mark.parametrize("D", [0.0, 1e-4])
def test_the_signed_D_is_unbiased_where_the_unsigned_one_reads_the_noise(contrast, D):
    """500 rendered frames: mean signed error within 3 standard errors of zero; the unsigned
    (a - b)/(a + b) of the same frames is Rayleigh-biased by ~1.25 sigma_D (> 0.8 sigma_D)."""
    e, eu = _signed_errors(contrast, D, 500, seed=int(1e5 * D) + len(contrast))
    se = e.std() / math.sqrt(len(e))
    assert abs(e.mean()) < 3 * se, (e.mean(), se)
    assert eu.mean() > 0.8 * e.std(), (eu.mean(), e.std())


@pytest.mark.parametrize("contrast", ["fluorescent", "brightfield"])
@pytest.mark.parametrize("D", [1e-3, 1e-2, 0.1])
def test_the_signed_D_tracks_the_truth_up_to_D_0_1(contrast, D):
    """200 frames: |mean error| < 3 s.e. + 1.5 % of D (the contour's gain error at D = 0.1,
    -0.6 +- 0.2 % fluorescent, components/data/camera_noise.json)."""
    e, _ = _signed_errors(contrast, D, 200, seed=int(1e4 * D) + len(contrast))
    assert abs(e.mean()) < 3 * e.std() / math.sqrt(len(e)) + 0.015 * D, (e.mean(), e.std())


def test_the_signed_D_of_a_cell_across_the_flow_is_negative_and_follows_cos_2phi():
    """Noise-free: D_x = -D for the major axis along y, ~D cos 2phi at 30 degrees; the unsigned
    D and the angle stay the cell's own."""
    r = bright_renderer()
    bg = r.background_frame(None)
    a, b = 6e-6, 4e-6
    D = (a - b) / (a + b)
    bound = 1.5 * sigma_D(0.086, math.sqrt(a * b) / r.p)
    for phi in (math.pi / 2, math.pi / 6):
        m = analyse(r.render(CellState(0.1e-6, 0.0, a=a, b=b, angle=phi), None), bg,
                    psf_sigma_px=r.objective.psf_sigma / r.p)
        c2, s2 = math.cos(phi) ** 2, math.sin(phi) ** 2
        X, Y = math.sqrt(a * a * c2 + b * b * s2), math.sqrt(a * a * s2 + b * b * c2)
        assert abs(m.D_x - (X - Y) / (X + Y)) < bound and abs(m.D - D) < bound
    assert abs((X - Y) / (X + Y) - D * math.cos(2 * phi)) < D ** 3


def _lattice_spread(sigma_denoise, method="contour", n=24, D=0.022, seed=4):
    """Spread and mean of the signed D error of noise-free brightfield frames (bench 60 fps, 40x)
    of a rigid cell along x at n random sub-pixel positions (expected frame in DN, not rounded,
    as components.camera.noise_model.LatticeError)."""
    from components.camera.camera import make_renderer
    from components.camera.noise_model import axes_for
    r = make_renderer("zeiss_40x_0.6", "bench_60fps", "brightfield", roi=(64, 64))
    sn = r.sensor
    dn = lambda E: np.clip(np.clip(E, 0, sn.full_well) / sn.gain + sn.offset, 0, 2 ** sn.bits - 1)
    bg = dn(r.expected(None))
    a, b = axes_for(D, R_CELL)
    rng = np.random.default_rng(seed)
    e = []
    for x, y in rng.uniform(-1, 1, (n, 2)) * r.p:
        m = analyse(dn(r.expected(CellState(x, y, 0.0, a, b))), bg, polarity=r.polarity,
                    psf_sigma_px=r.objective.psf_sigma / r.p, sigma_denoise=sigma_denoise, method=method)
        assert m.found
        e.append(m.D_x - D)
    return float(np.std(e)), float(np.mean(e))


def test_the_anti_alias_filter_removes_the_pixel_lattice_error():
    """image_analysis step 3: with the 2 px filter the noise-free D of a cell at random sub-pixel
    positions spreads by < 1.5e-4, a sixth of the per-frame sigma (8.5e-4, the bias table,
    scenarios/results/classify.md section 1); with the old 1 px filter by > 3e-4
    (4.1e-4 measured over 200 positions), the error that made a held cell's D jump with
    every flow step (section 4)."""
    new, _ = _lattice_spread(2.0)
    old, _ = _lattice_spread(1.0)
    assert new < 1.5e-4 and old > 3e-4 and old > 3 * new, (new, old)


def test_the_intensity_moments_recover_the_ellipse_at_any_sub_pixel_position():
    """method="moments": a band-limited image's moments do not depend on its sub-pixel
    position; less the PSF and pixel-box variance they are the uniform ellipse's a^2/4, b^2/4:
    spread < 1e-4 and |mean error| < 2e-4 of the noise-free D over random positions, and a
    large D (0.2, angle 0.5) recovered to 1e-3 with its angle to 2 mrad."""
    spread, mean = _lattice_spread(2.0, "moments")
    assert spread < 1e-4 and abs(mean) < 2e-4, (spread, mean)
    r = bright_renderer()
    bg = r.background_frame(None)
    a, b, phi = 6e-6, 4e-6, 0.5
    m = analyse(r.render(CellState(0.13e-6, -0.21e-6, a=a, b=b, angle=phi), None), bg,
                psf_sigma_px=r.objective.psf_sigma / r.p, method="moments")
    assert m.found and abs(m.D - 0.2) < 1e-3 and abs(-m.angle - phi) < 2e-3, (m.D, m.angle)

"""The compiled window analysis (components.camera.compiled_analysis) is the Python path of
image_analysis.analyse to round-off, frame by frame (issue 14, the rendered camera's cost):
same status, the same contour points bit for bit, the same level and area bit for bit,
centre, axes, D and snr to round-off; and the Python path is used when no C compiler works."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage

from components.camera import compiled_analysis
from components.camera.camera import Camera
from components.camera.image_analysis import analyse
from components.camera.noise_model import axes_for

pytestmark = pytest.mark.skipif(compiled_analysis.library() is None, reason="no C compiler")

BITWISE = ("found", "status", "area", "level")
# snr divides by the noise estimate, a sum of squares that numpy leaves to BLAS (its order)
ROUND_OFF = ("x", "y", "a", "b", "angle", "D", "D_x", "quality", "snr")


def assert_same(mp, mc, rel=1e-11):
    """Python (mp) and compiled (mc) measurements: equal statuses, levels and boundary point
    sets; the fitted quantities within ``rel`` of the Python value's scale (round-off of the
    fit's summation order; the axes ~10 px, the centre ~30-130 px)."""
    for key in BITWISE:
        u, v = getattr(mp, key), getattr(mc, key)
        assert u == v or (isinstance(u, float) and math.isnan(u) and math.isnan(v)), (key, u, v)
    for key in ROUND_OFF:
        u, v = getattr(mp, key), getattr(mc, key)
        if isinstance(u, float) and math.isnan(u):
            assert math.isnan(v), key
        else:
            assert abs(u - v) <= rel * max(abs(u), 1.0), (key, u, v)
    if mp.boundary is not None:
        order = lambda b: b[np.lexsort((b[:, 1], b[:, 0]))]   # noqa: E731
        np.testing.assert_array_equal(order(mp.boundary), order(mc.boundary))


def both(frame, background=None, **kw):
    return (analyse(frame, background, keep_boundary=True, compiled=False, **kw),
            analyse(frame, background, keep_boundary=True, compiled=True, **kw))


@pytest.mark.parametrize("contrast", ["fluorescent", "brightfield"])
def test_camera_frames_same_as_python(contrast):
    """The camera's rendered frames of a drifting D = 0.03 cell (the main job's set-up), in the
    window around the last centre and on the full frame."""
    cam = Camera("camera", camera="bench_60fps", fidelity="render", seed=3, roi_width=256, roi_height=240,
                 contrast=contrast, keep_every=1)
    r = cam.renderer
    a, b = axes_for(0.03, 5e-6)
    seen = set()
    for k in range(40):
        cam.set_inputs({"x": 2e-6 * np.sin(0.3 * k), "y": 1e-6 * np.cos(0.2 * k), "a": a, "b": b,
                        "angle": 0.4 * k, "vx": 0.0, "vy": 0.0})
        cam.sample(k * cam.sample_period, cam.u.copy())
        cam.queue.popleft()
        _, frame, m = cam.kept[-1]
        for hint in (None, (m.x, m.y) if m.found else None):
            mp, mc = both(frame, cam.background, polarity=r.polarity, psf_sigma_px=r.objective.psf_sigma / r.p,
                          hint=hint, search_window=25)
            assert_same(mp, mc)
            seen.add(mp.status)
    assert "ok" in seen


def blobs(rng, shape=(51, 51)):
    """A noisy window with 1-3 blurred ellipses (one possibly with a hole, one possibly cut by
    the border) on a smooth background."""
    H, W = shape
    yy, xx = np.mgrid[0:H, 0:W].astype(float)
    img = 50.0 + 5.0 * xx / W + rng.normal(0.0, rng.uniform(1.0, 8.0), shape)
    for _ in range(rng.integers(1, 4)):
        xc, yc = rng.uniform(-3, W + 3), rng.uniform(-3, H + 3)
        a, b, th = rng.uniform(2, 12), rng.uniform(2, 10), rng.uniform(0, np.pi)
        u = ((xx - xc) * np.cos(th) + (yy - yc) * np.sin(th)) / a
        v = (-(xx - xc) * np.sin(th) + (yy - yc) * np.cos(th)) / b
        rho = u * u + v * v
        cell = (rho < 1.0) & ~((rho < 0.15) if rng.random() < 0.3 else False)
        img += rng.uniform(20, 200) * ndimage.gaussian_filter(cell.astype(float), rng.uniform(0.3, 1.5))
    return np.round(img)


def test_random_windows_same_as_python():
    """Random windows: every status (no_object, too_small, edge, fit_failed, ok, poor_fit) and
    the selection among several objects, holes and saddles of the marching squares."""
    rng = np.random.default_rng(7)
    seen = set()
    for k in range(300):
        shape = (int(rng.integers(16, 70)), int(rng.integers(16, 70)))
        frame = blobs(rng, shape)
        kw = dict(min_area=int(rng.integers(5, 40)), edge_level=float(rng.uniform(0.3, 0.7)),
                  sigma_denoise=float(rng.choice([1.0, 2.0, 2.5])), polarity=1)
        mp, mc = both(frame, **kw)
        assert_same(mp, mc)
        seen.add(mp.status)
    assert {"ok", "edge", "no_object"} <= seen, seen


def test_cell_free_and_flat_windows():
    rng = np.random.default_rng(8)
    for frame in (np.full((32, 40), 100.0), 100.0 + rng.normal(0, 3, (32, 40))):
        mp, mc = both(frame)
        assert_same(mp, mc)
        assert not mc.found


def test_python_path_without_compiler(monkeypatch, tmp_path):
    """With an empty cache and no compiler, the library is None and analyse measures the same
    frame as the Python path, bit for bit (it is the Python path)."""
    rng = np.random.default_rng(9)
    frames = [blobs(rng) for _ in range(5)]
    compiled = [analyse(f, keep_boundary=True) for f in frames]
    monkeypatch.setenv("COSIM_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", str(tmp_path / "no_such_cc"))
    compiled_analysis.library.cache_clear()
    try:
        assert compiled_analysis.library() is None
        for f, mc in zip(frames, compiled):
            mp = analyse(f, keep_boundary=True)
            ref = analyse(f, keep_boundary=True, compiled=False)
            for key in BITWISE + ROUND_OFF:
                u, v = getattr(mp, key), getattr(ref, key)
                assert u == v or (isinstance(u, float) and math.isnan(u) and math.isnan(v)), key
            assert_same(mp, mc)
    finally:
        compiled_analysis.library.cache_clear()


@pytest.mark.parametrize("flip", [False, True])
def test_saddle_between_diagonal_objects(flip):
    """Two bright squares touching at a corner: one 8-connected object, but at the corner's
    saddle square scikit-image's "low" rule separates their contours, so the longest contour
    is one square's (case 9 of the marching squares, case 6 mirrored)."""
    rng = np.random.default_rng(10)
    frame = rng.normal(0.0, 0.01, (44, 44))
    frame[10:20, 10:20] += 100.0
    frame[20:32, 20:32] += 100.0
    if flip:
        frame = frame[:, ::-1].copy()
    mp, mc = both(frame, sigma_denoise=1.0, max_residual=10.0)
    assert_same(mp, mc)
    assert mp.boundary is not None and mp.boundary[:, 1].min() > 18.0       # the lower square's only


def test_equal_objects_first_in_raster_order():
    """Two objects of equal area: the first label (raster order of its first pixel) is taken,
    as np.argmax over scipy's labels does."""
    rng = np.random.default_rng(11)
    frame = rng.normal(0.0, 0.01, (40, 60))
    frame[14:24, 36:46] += 100.0         # first in raster order (its top row is higher)
    frame[16:26, 8:18] += 100.0
    mp, mc = both(frame, sigma_denoise=1.0, max_residual=10.0)
    assert_same(mp, mc)
    assert mp.found and mp.x > 30

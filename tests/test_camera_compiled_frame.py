"""The analysis window's compiled pixels (components.camera.compiled_frame): the shot noise is
Poisson of the expected photo-electrons, the expected image is the renderer's, the sensor is
Renderer.digitise's, and a seed reproduces the frame."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from components.camera import compiled_frame
from components.camera.camera import make_renderer
from components.camera.noise_model import axes_for
from components.camera.render import CellState

pytestmark = pytest.mark.skipif(compiled_frame.library() is None, reason="no C compiler")

# the window's range of means: fluorescent wall / fluid background (~10-20 e-) to the cell's
# plateau (~220 e-), brightfield (~4000-12000 e-), and each branch of the sampler (f < 1 only,
# integer tables, coarse tables from 1024, the 16384 loop)
MEANS = (0.37, 3.0, 9.99, 10.0, 19.74, 63.9, 220.23, 1023.5, 1024.0, 4000.7, 12345.6, 20000.1, 40000.2)


def _chi_square_p(counts: np.ndarray, lam: float) -> float:
    """p-value of the counts against Poisson(lam), bins merged until each expects >= 20."""
    lo, hi = int(counts.min()), int(counts.max())
    k = np.arange(lo, hi + 1)
    observed = np.bincount(counts.astype(int) - lo, minlength=k.size).astype(float)
    expected = stats.poisson.pmf(k, lam) * counts.size
    expected[0] += stats.poisson.cdf(lo - 1, lam) * counts.size
    expected[-1] += stats.poisson.sf(hi, lam) * counts.size
    obs_b, exp_b, o, e = [], [], 0.0, 0.0
    for ob, ex in zip(observed, expected):
        o, e = o + ob, e + ex
        if e >= 20.0:
            obs_b.append(o)
            exp_b.append(e)
            o = e = 0.0
    obs_b[-1] += o
    exp_b[-1] += e
    return float(stats.chisquare(obs_b, exp_b).pvalue)


@pytest.mark.parametrize("lam", MEANS)
def test_the_shot_noise_is_poisson_of_the_mean(lam):
    """Mean and variance lam (5 s.e.) and the counts' histogram against the Poisson pmf
    (chi-square p > 1e-3; a table shifted by one count, a dropped fraction or a wrong tail
    fails it)."""
    n = 100_000
    counts = compiled_frame.poisson(compiled_frame.library(), np.random.default_rng(int(lam * 100)), np.full(n, lam))
    assert np.all(counts == np.round(counts)) and counts.min() >= 0
    assert abs(counts.mean() - lam) < 5 * math.sqrt(lam / n)
    # the variance's s.e. for Poisson: sqrt((2 lam^2 + lam) / n)
    assert abs(counts.var() - lam) < 5 * math.sqrt((2 * lam * lam + lam) / n)
    assert _chi_square_p(counts, lam) > 1e-3


def test_the_shot_noise_of_a_window_of_means_is_poisson_pixel_by_pixel():
    """A window of different means (every pixel its own): the standardised counts
    (k - lam) / sqrt(lam) have mean 0 and variance 1, and the probability integral transform
    (randomised for the discrete counts) is uniform (Kolmogorov-Smirnov)."""
    rng = np.random.default_rng(4)
    lam = np.exp(rng.uniform(math.log(0.5), math.log(15000.0), 51 * 51))
    draws = np.array([compiled_frame.poisson(compiled_frame.library(), rng, lam) for _ in range(40)])
    zs = (draws - lam) / np.sqrt(lam)
    assert abs(zs.mean()) < 5 / math.sqrt(zs.size)
    assert abs(zs.var() - 1.0) < 5 * math.sqrt(2.0 / zs.size)
    v = rng.uniform(size=draws.shape)
    pit = stats.poisson.cdf(draws - 1, lam) + v * stats.poisson.pmf(draws, lam)
    assert stats.kstest(pit.ravel(), "uniform").pvalue > 1e-3


def test_a_seed_reproduces_the_draws_and_advances_the_generator():
    lib = compiled_frame.library()
    lam = np.linspace(0.1, 300.0, 500)
    a, b = np.random.default_rng(11), np.random.default_rng(11)
    assert np.array_equal(compiled_frame.poisson(lib, a, lam), compiled_frame.poisson(lib, b, lam))
    assert a.random() == b.random()
    assert a.random() != np.random.default_rng(11).random()      # the generator's stream moved on


def test_invalid_means_are_refused():
    lib = compiled_frame.library()
    for bad in (math.nan, 1e11):
        with pytest.raises(ValueError):
            compiled_frame.poisson(lib, np.random.default_rng(0), np.array([1.0, bad]))


def _cells():
    a, b = axes_for(0.05, 5e-6)
    p = 0.62e-6
    # at rest, moving (motion blur over 1 and 3 sub-segments), off-centre in the window, and with
    # its patch cut by the window's side
    return [CellState(0.13 * p, -0.21 * p, 0.0, a, b, 0.3),
            CellState(0.4 * p, 0.1 * p, 0.0, a, b, -0.7, 6e-6, 2e-6),
            CellState(-0.2 * p, 0.3 * p, 0.0, a, b, 1.1, 1.5e-4, -5e-5),
            CellState(14.6 * p, -9.3 * p, 0.0, a, b, 0.0)]


@pytest.mark.parametrize("contrast", ["fluorescent", "brightfield"])
def test_the_window_image_is_the_renderers_expected_image(contrast):
    """The compiled expected image equals Renderer.expected (the profile's tensordot) to
    round-off on windows that hold the cell, part of it, or none of it."""
    r = make_renderer(camera="bench_60fps", contrast=contrast, roi=(256, 240))
    r.cached_map = True
    lib = compiled_frame.library()
    sc = r.scene
    gain = r.p ** 2 * r.exposure * sc.phi_cell * (r.objective.na / 0.6) ** 2
    served = 0
    for cell in _cells():
        for win in ((slice(95, 146), slice(103, 154)), (slice(100, 130), slice(120, 170)),
                    (slice(0, 30), slice(0, 40))):
            ra, ca, H, W = win[0].start, win[1].start, win[0].stop - win[0].start, win[1].stop - win[1].start
            ref = r.expected(cell, win)
            rho, L, r0, r1, c0, c1 = r._patch(cell)
            prof = r._cell_profile(cell, rho)
            m = int(math.ceil(math.hypot(*L) / prof.h)) if (L[0] or L[1]) else 0
            patch = (r0, r1, c0, c1, prof, float(r.xc[c0]), float(r.yc[r0]), cell.x, cell.y, L[0], L[1], m)
            out = compiled_frame.window_frame(lib, np.random.default_rng(0), (ra, ca, H, W), r._bg, r._illum,
                                              patch if not r.light_misses(cell, win) else None,
                                              contrast == "fluorescent", gain, sc.k_cell, r.sensor)
            assert out is not None
            served += not r.light_misses(cell, win)
            np.testing.assert_allclose(out[1], ref, rtol=1e-13, atol=1e-13 * ref.max())
    assert served >= 8


@pytest.mark.parametrize("contrast", ["fluorescent", "brightfield"])
def test_the_window_frame_has_digitises_statistics(contrast):
    """The compiled window frame against Renderer.digitise of the same expected image, 400
    frames each: per-pixel mean and variance of the DN agree (pooled, 5 s.e.), and their DN
    histograms over the window agree (two-sample chi-square)."""
    r = make_renderer(camera="bench_60fps", contrast=contrast, roi=(256, 240))
    r.cached_map = True
    a, b = axes_for(0.05, 5e-6)
    cell = CellState(0.13 * r.p, -0.21 * r.p, 0.0, a, b, 0.3, 6e-6, 0.0)
    win = (slice(95, 146), slice(103, 154))
    rng_c, rng_n = np.random.default_rng(21), np.random.default_rng(22)
    E = r.expected(cell, win)
    comp = np.array([r.window_frame(cell, win, rng_c) for _ in range(400)], float)
    ref = np.array([r.digitise(E, rng_n) for _ in range(400)], float)
    n = comp.shape[0]
    dmean = comp.mean(axis=0) - ref.mean(axis=0)
    se = np.sqrt((comp.var(axis=0) + ref.var(axis=0)) / n)
    assert abs(dmean.mean()) < 5 * np.sqrt((se ** 2).mean() / dmean.size)
    v = ref.var(axis=0)
    ratio = comp.var(axis=0).sum() / v.sum()
    # each variance estimate has s.e. ~ sqrt(2 / n) v: the ratio's, two samples
    assert abs(ratio - 1.0) < 5 * math.sqrt(2.0 * 2.0 / n * (v ** 2).sum()) / v.sum()
    hc = np.bincount(comp.astype(int).ravel(), minlength=256)
    hn = np.bincount(ref.astype(int).ravel(), minlength=256)
    keep = (hc + hn) >= 20
    table = np.array([np.append(hc[keep], hc[~keep].sum()), np.append(hn[keep], hn[~keep].sum())])
    table = table[:, table.sum(axis=0) > 0]
    assert stats.chi2_contingency(table)[1] > 1e-3


def test_without_a_compiler_the_window_is_digitised_by_numpy(monkeypatch, tmp_path):
    """No compiler: Renderer.window_frame is Renderer.digitise of the expected window, draw
    for draw."""
    r = make_renderer(camera="bench_60fps", roi=(256, 240))
    r.cached_map = True
    cell = _cells()[1]
    win = (slice(95, 146), slice(103, 154))
    monkeypatch.setenv("COSIM_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", str(tmp_path / "no_such_cc"))
    compiled_frame.library.cache_clear()
    try:
        assert compiled_frame.library() is None
        got = r.window_frame(cell, win, np.random.default_rng(5))
        want = r.digitise(r.expected(cell, win), np.random.default_rng(5))
        assert np.array_equal(got, want)
    finally:
        compiled_frame.library.cache_clear()


@pytest.mark.parametrize("lam", [20.3, 220.23, 4000.7])
def test_the_tails_beyond_four_sigma_are_drawn_as_often_as_poisson(lam):
    """The tables keep the tails (a table cut at 1e-3 of the mode, 3.7 sigma, fails): the
    fraction of 10^6 counts beyond lam +- 4 sqrt(lam) against Poisson's (5 s.e.)."""
    n = 1_000_000
    counts = compiled_frame.poisson(compiled_frame.library(), np.random.default_rng(7), np.full(n, lam))
    lo, hi = lam - 4 * math.sqrt(lam), lam + 4 * math.sqrt(lam)
    p = stats.poisson.cdf(math.ceil(lo) - 1, lam) + stats.poisson.sf(math.floor(hi), lam)
    seen = np.count_nonzero((counts < lo) | (counts > hi)) / n
    assert abs(seen - p) < 5 * math.sqrt(p / n)

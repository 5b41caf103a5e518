"""The analysis's faster kernels are the library calls they replace (issue 14, speed): the
cached-weight Gaussian is ndimage.gaussian_filter, the complement labelling is
ndimage.binary_fill_holes, and the contour gain's Python-float cubic is scipy's PCHIP."""
from __future__ import annotations

import numpy as np
from scipy import ndimage
from scipy.interpolate import PchipInterpolator

from components.camera.image_analysis import _fill_holes, _gaussian_weights
from components.camera.noise_model import _Cubic


def test_cached_gaussian_is_gaussian_filter():
    rng = np.random.default_rng(0)
    for k in range(40):
        g = rng.normal(size=(rng.integers(8, 60), rng.integers(8, 60))) * 10
        for sigma in (1.0, 2.0, 2.5):
            w = _gaussian_weights(sigma, 3.0)
            ours = ndimage.correlate1d(ndimage.correlate1d(g, w, axis=0), w, axis=1)
            np.testing.assert_allclose(ours, ndimage.gaussian_filter(g, sigma, truncate=3.0), rtol=0, atol=1e-12)


def test_fill_holes_is_binary_fill_holes():
    rng = np.random.default_rng(1)
    for k in range(60):
        shape = (rng.integers(3, 40), rng.integers(3, 40))
        m = ndimage.gaussian_filter(rng.random(shape), rng.uniform(0.5, 2.0)) > rng.uniform(0.45, 0.55)
        assert np.array_equal(_fill_holes(m), ndimage.binary_fill_holes(m))
    ring = np.zeros((9, 9), bool)
    ring[2:7, 2:7] = True
    ring[4, 4] = False                                   # a hole: filled
    assert _fill_holes(ring)[4, 4]
    assert not _fill_holes(ring)[0, 0]


def test_python_float_cubic_is_pchip():
    rng = np.random.default_rng(2)
    x = np.sort(rng.uniform(1.0, 9.0, 8))
    p = PchipInterpolator(x, rng.normal(size=8))
    c = _Cubic(p)
    for v in np.concatenate([x, rng.uniform(x[0], x[-1], 200)]):
        assert abs(c(float(v)) - float(p(v))) <= 1e-12 * (1 + abs(float(p(v))))

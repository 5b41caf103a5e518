"""Render mode makes the sensor noise of the analysis window only, the rest when it is needed
(issue 14, speed): the analysis' full-frame fallback and a kept frame see a complete frame."""
from __future__ import annotations

import numpy as np

from components.camera.camera import Camera
from components.camera.noise_model import axes_for


def _sample(cam, k, x, a, b):
    cam.set_inputs({"x": x, "y": 0.0, "a": a, "b": b, "angle": 0.0})
    cam.sample(k * cam.sample_period, cam.u.copy())
    return cam.queue.popleft()[2]


def test_a_cell_that_left_the_window_is_found_on_the_completed_frame():
    a, b = axes_for(0.05, 5e-6)
    cam = Camera("cam", camera="bench_60fps", contrast="brightfield", seed=1, keep_last=1)
    first = _sample(cam, 0, 0.0, a, b)
    jump = 40 * cam.renderer.p           # 40 px: outside the ~24 px window around the last centre
    second = _sample(cam, 1, jump, a, b)
    assert first is not None and second is not None
    assert abs(second["x_meas"] - jump) < 0.2 * cam.renderer.p
    frame = cam.last_frames[-1][1]
    # a kept frame is complete: every pixel digitised (brightfield: the background is bright)
    assert frame.min() > 0


def test_the_window_pixels_have_the_full_frames_noise():
    """Same expected image, window-only path against the full path: mean and spread of
    frame - expected over the window agree (Poisson + read noise are per pixel)."""
    cam = Camera("cam", camera="bench_60fps", contrast="brightfield", seed=2)
    r = cam.renderer
    E = r.expected(None)
    win = (slice(100, 160), slice(90, 170))
    full, part = [], []
    for _ in range(20):
        full.append(r.digitise(E, cam.rng)[win].astype(float))
        g, complete = cam._frame(None, win)
        assert not g[0, 0] and g[win].min() > 0      # outside not made yet
        part.append(g[win].astype(float))
    full, part = np.array(full), np.array(part)
    n = full.size
    assert abs(full.mean() - part.mean()) < 4 * full.std(axis=0).mean() * np.sqrt(2.0 / n)
    assert 0.97 < part.std(axis=0).mean() / full.std(axis=0).mean() < 1.03

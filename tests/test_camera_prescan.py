"""The whole-ROI pre-scan of the render mode (issue 14, cell-free frames): the binned draw and
the pixels made from it are one frame with the sensor's statistics, and the pre-scan's
statistic is a unit normal on cell-free frames."""
from __future__ import annotations

import numpy as np

from components.camera.camera import Camera, Prescan, _pair_sums
from components.camera.noise_model import axes_for
from components.camera.render import CellState


def _cell_frame(contrast, seed=3, roi=(40, 36)):
    cam = Camera("cam", camera="bench_60fps", contrast=contrast, seed=seed, roi_width=roi[0],
                 roi_height=roi[1], background_frames=1)
    a, b = axes_for(0.05, 5e-6)
    return cam, cam.renderer.expected(CellState(0.7e-6, -0.3e-6, 0.0, a, b, 0.4))


def test_bin_sums_are_the_sums_of_the_pixels_made_from_them():
    """Brightfield (no clipping): each pixel's DN is its electrons rounded, so a bin's DN sum
    times the gain is within 16 x 0.5 DN of the drawn bin sum; the 36 x 40 ROI has partial
    bins at no side, 38 x 42 at two (fewer pixels)."""
    for roi in ((40, 36), (42, 38)):
        cam, E = _cell_frame("brightfield", roi=roi)
        r = cam.renderer
        g, off = r.sensor.gain, r.sensor.offset
        for _ in range(5):
            sums, pixels = r.draw_binned(E, cam.rng, 4)
            frame = pixels().astype(float)
            assert frame.shape == E.shape
            back = np.zeros(sums.shape)
            H, W = E.shape
            for i in range(sums.shape[0]):
                for j in range(sums.shape[1]):
                    back[i, j] = ((frame[4 * i:4 * i + 4, 4 * j:4 * j + 4] - off) * g).sum()
            assert np.all(np.abs(back - sums) <= 16 * 0.5 * g + 1e-6)


def test_pixels_from_the_binned_draw_have_the_digitised_frames_statistics():
    """Per pixel mean and variance, and the covariance of two pixels of one bin, against
    independent `digitise` frames of the same expectation (fluorescent: shot noise, read noise
    and the ADC's rounding and clipping at 0 all matter at 0.2 DN per pixel of background)."""
    cam, E = _cell_frame("fluorescent")
    r = cam.renderer
    n = 400
    made = np.array([r.draw_binned(E, cam.rng, 4)[1]() for _ in range(n)], float)
    ref = np.array([r.digitise(E, cam.rng) for _ in range(n)], float)
    for a, b in ((made.mean(0), ref.mean(0)), (made.var(0), ref.var(0))):
        d = a - b            # independent across pixels: its pixel mean against its standard error
        assert abs(d.mean()) < 4 * d.std() / np.sqrt(d.size)
        assert abs(d.mean()) < 0.01 * b.mean()
    # two pixels inside one bin (their multinomial split and read-noise construction) are uncorrelated
    x, y = made[:, 10, 9], made[:, 10, 10]
    c = np.corrcoef(x, y)[0, 1]
    assert abs(c) < 4 / np.sqrt(n)


def test_the_prescan_statistic_is_a_unit_normal_on_cell_free_frames():
    for contrast in ("fluorescent", "brightfield"):
        cam = Camera("cam", camera="bench_60fps", contrast=contrast, seed=5, roi_width=256,
                     roi_height=240, background_frames=1)
        r, ps = cam.renderer, cam.prescan
        E = r.expected(None)
        z = np.array([_pair_sums(ps.polarity * (r.draw_binned(E, cam.rng, Prescan.BIN)[0] - ps.expected))
                      / (ps.threshold / Prescan.SIGMA) for _ in range(10)])
        assert abs(z.mean()) < 0.03 and abs(z.std() - 1.0) < 0.03, (contrast, z.mean(), z.std())


def test_a_cell_free_frame_is_not_analysed_and_a_kept_one_is_complete():
    cam = Camera("cam", camera="bench_60fps", contrast="brightfield", seed=1, keep_last=1,
                 background_frames=1)
    a, b = axes_for(0.05, 5e-6)
    cam.set_inputs({"x": 300e-6, "y": 0.0, "a": a, "b": b, "angle": 0.0})
    cam.sample(0.0, cam.u.copy())
    assert cam.queue.popleft()[2] is None
    assert cam.last_measurement.status == "prescan"
    frame = cam.last_frames[-1][1]
    assert frame.shape == (cam.renderer.sensor.height, cam.renderer.sensor.width) and frame.min() > 0
    cam.set_inputs({"x": 0.0, "y": 0.0, "a": a, "b": b, "angle": 0.0})
    cam.sample(cam.sample_period, cam.u.copy())
    assert cam.queue.popleft()[2] is not None


def test_cached_cell_free_draw_is_the_drawn_background():
    """draw_binned(None) (the cell-free frame's bin sums made once) draws the same sums and
    pixels, bit for bit, as draw_binned of the cell-free expectation with the same generator;
    where light_misses says so, the expected frame is the cell-free one (and a cell in the
    ROI is not missed)."""
    for contrast, roi in (("fluorescent", (42, 38)), ("brightfield", (40, 36))):
        cam, _ = _cell_frame(contrast, roi=roi)
        r = cam.renderer
        for k in range(3):
            cached, direct = np.random.default_rng(k), np.random.default_rng(k)
            s1, p1 = r.draw_binned(None, cached, Prescan.BIN)
            s2, p2 = r.draw_binned(r.expected(None), direct, Prescan.BIN)
            np.testing.assert_array_equal(s1, s2)
            np.testing.assert_array_equal(p1(), p2())
        a, b = axes_for(0.05, 5e-6)
        misses = []
        for x in np.linspace(-40e-6, 40e-6, 33):
            cell = CellState(x, 0.0, 0.0, a, b, 0.0)
            misses.append(r.light_misses(cell))
            assert np.array_equal(r.expected(cell), r.expected(None)) or not misses[-1], x
        assert any(misses) and not all(misses) and not r.light_misses(CellState(0.0, 0.0, 0.0, a, b, 0.0))


def test_a_frame_the_cells_light_misses_is_not_drawn_unless_kept():
    """A rendered frame whose cell lies 300 um outside the ROI (its light misses it) is not found
    and draws nothing from the camera's generator (its state is unchanged); the same frame kept
    (keep_every) is drawn whole and pre-scanned as before, and a cell in view is still found."""
    a, b = axes_for(0.05, 5e-6)
    for keep_every, drawn in ((0, False), (1, True)):
        cam = Camera("cam", camera="bench_60fps", contrast="fluorescent", seed=4, keep_every=keep_every,
                     background_frames=1)
        cam.set_inputs({"x": 300e-6, "y": 0.0, "a": a, "b": b, "angle": 0.0})
        state = cam.rng.bit_generator.state
        cam.sample(0.0, cam.u.copy())
        assert cam.queue.popleft()[2] is None
        assert (cam.rng.bit_generator.state != state) == drawn
        assert cam.last_measurement.status == ("prescan" if drawn else "no_light")
        if drawn:
            frame = cam.kept[-1][1]
            assert frame.shape == (cam.renderer.sensor.height, cam.renderer.sensor.width)
        cam.set_inputs({"x": 0.0, "y": 0.0, "a": a, "b": b, "angle": 0.0})
        cam.sample(cam.sample_period, cam.u.copy())
        assert cam.queue.popleft()[2] is not None

"""The least-squares centre fit (components.camera.centre_fit) and the centre's Cramer-Rao bound."""
import math

import numpy as np
import pytest

from components.camera import noise_model
from components.camera.camera import Camera, make_renderer, window_half_width
from components.camera.centre_fit import CentreFitter, centre_cramer_rao, pixel_fisher_information
from components.camera.image_analysis import analyse
from components.camera.render import CellState
from cosim.component import ParameterError


def test_pixel_information_without_adc_is_that_of_a_gaussian_of_variance_e_plus_read_noise():
    E, s = np.array([5.0, 50.0, 500.0]), 10.0
    v = E + s * s
    assert np.allclose(pixel_fisher_information(E, 1.0, s, 0.0, None), 1 / v + 0.5 / v ** 2)


def test_a_fine_adc_keeps_the_information_and_a_coarse_one_loses_it_as_its_step_noise():
    E, s = np.array([40.0, 400.0, 4000.0]), 30.0
    raw = pixel_fisher_information(E, 1.0, s, 0.0, None)
    fine = pixel_fisher_information(E, 0.5, s, 100.0, 16)          # 0.5 e-/DN
    assert np.allclose(fine, raw, rtol=2e-3)
    g = 20.0                                                        # step / noise 0.3-0.6: still Sheppard's regime
    coarse = pixel_fisher_information(E, g, s, 100.0, 16)
    assert np.all(coarse < raw)
    assert np.allclose(coarse, 1.0 / (E + s * s + g * g / 12.0), rtol=0.03)


def _errors(contrast, R, pos, n, seed):
    """Centre errors (m) of the contour and the fit over n frames of a still cell at pos."""
    r = make_renderer("zeiss_40x_0.6", "bench_60fps", contrast, roi=(96, 96))
    r.cached_map = True
    cg = noise_model.ContourGain(noise_model.load(noise_model.noise_key("zeiss_40x_0.6", "bench_60fps", contrast)))
    rng = np.random.default_rng(seed)
    bg = r.background_frame(rng, 256)
    fitter = CentreFitter(r)
    cell = CellState(*pos, 0.0, R, R, 0.0)
    col, row = r.to_pixel(*pos)
    hw = window_half_width(R / r.p, 0.0, r.objective.psf_sigma / r.p, 2.0)
    ec, ef = [], []
    for _ in range(n):
        frame = r.render(cell, rng)
        m = analyse(frame, bg, polarity=r.polarity, psf_sigma_px=r.objective.psf_sigma / r.p,
                    hint=(col, row), search_window=hw)
        assert m.found
        a, b = noise_model.axes_for(m.D, cg.true_radius(math.sqrt(m.a * m.b) * r.p))
        f = fitter.fit(frame, bg, m.x, m.y, a, b, -m.angle)
        assert f is not None and f.converged
        ec.append(((m.x - col) * r.p, (m.y - row) * r.p))
        ef.append(((f.col - col) * r.p, (f.row - row) * r.p))
    return np.array(ec), np.array(ef), centre_cramer_rao(r, cell)


@pytest.mark.parametrize("contrast", ["fluorescent", "brightfield"])
@pytest.mark.parametrize("R, frac", [(3e-6, (0.13, 0.41)), (5e-6, (0.5, -0.27)), (7e-6, (-0.38, 0.05))])
def test_the_fit_is_unbiased_and_near_the_bound_and_beats_the_contour(contrast, R, frac):
    """Known truth at sub-pixel positions and radii: the fit's mean error is within 4 standard
    errors (+ 1 nm) of 0 on each axis, its spread within 1.35x the Cramer-Rao bound and below
    the contour's."""
    p = 0.62e-6
    pos = (4e-6 + frac[0] * p, -3e-6 + frac[1] * p)
    n = 80
    ec, ef, crb = _errors(contrast, R, pos, n, seed=11)
    sf, sc = ef.std(axis=0, ddof=1), ec.std(axis=0, ddof=1)
    assert np.all(np.abs(ef.mean(axis=0)) < 4 * sf / math.sqrt(n) + 1e-9)
    bound = np.array([crb["sigma_x"], crb["sigma_y"]])
    assert np.all(sf >= 0.8 * bound)            # a bound: a much smaller spread would mean a wrong bound
    assert np.all(sf < 1.35 * bound)
    assert np.all(sf < sc)


def test_the_camera_reports_the_fitted_centre_with_less_noise_than_the_contour():
    def spread(method):
        cam = Camera("cam", camera="bench_60fps", contrast="fluorescent", seed=4, roi_width=96,
                     roi_height=96, centre_method=method)
        xs = []
        t, dt = 0.0, 1.0 / 60
        for _ in range(60):
            cam.set_inputs({"x": 1.3e-6, "y": -0.7e-6, "a": 5e-6, "b": 5e-6})
            cam.do_step(t, dt)
            t += dt
            o = cam.get_outputs()
            if o["found"]:
                xs.append((o["x_meas"] - 1.3e-6, o["y_meas"] + 0.7e-6))
        return np.array(xs)
    c, f = spread("contour"), spread("fit")
    assert len(c) > 50 and len(f) > 50
    assert np.all(f.std(axis=0) < 0.85 * c.std(axis=0))
    assert np.all(np.abs(f.mean(axis=0)) < 15e-9)


def test_a_bad_centre_method_and_the_fit_in_ideal_mode_are_refused():
    with pytest.raises(ParameterError):
        Camera("cam", centre_method="median")
    with pytest.raises(ParameterError):
        Camera("cam", fidelity="ideal", centre_method="fit")


@pytest.mark.parametrize("da_px, db_px, angle", [(0.15, 0.15, 0.0), (0.15, -0.15, 0.5)])
def test_a_model_shape_off_by_the_rebuild_tolerance_leaves_the_centre_unbiased(da_px, db_px, angle):
    """The profile is rebuilt only when the mean shape moves by 0.15 px (centre_fit docstring): a
    model 0.15 px too large, or 0.15 px too elongated at an angle, fitted to a round 5 um cell."""
    r = make_renderer("zeiss_40x_0.6", "bench_60fps", "fluorescent", roi=(96, 96))
    r.cached_map = True
    rng = np.random.default_rng(5)
    bg = r.background_frame(rng, 256)
    fitter = CentreFitter(r, shape_weight=1.0)
    R = 5e-6
    pos = (4e-6 + 0.31 * r.p, -3e-6 - 0.22 * r.p)
    cell = CellState(*pos, 0.0, R, R, 0.0)
    col, row = r.to_pixel(*pos)
    n, e = 80, []
    for _ in range(n):
        f = fitter.fit(r.render(cell, rng), bg, col + 0.05, row - 0.05, R + da_px * r.p, R + db_px * r.p, angle)
        assert f is not None and f.converged
        e.append(((f.col - col) * r.p, (f.row - row) * r.p))
    e = np.array(e)
    crb = centre_cramer_rao(r, cell)
    assert np.all(np.abs(e.mean(axis=0)) < 4 * e.std(axis=0, ddof=1) / math.sqrt(n) + 1e-9)
    assert np.all(e.std(axis=0, ddof=1) < 1.35 * np.array([crb["sigma_x"], crb["sigma_y"]]))


def test_the_fits_model_and_its_slopes_are_the_profiles_value_and_central_differences():
    from components.camera.render import CellProfile
    r = make_renderer("zeiss_40x_0.6", "bench_60fps", "fluorescent", roi=(96, 96))
    cell = CellState(1.37e-6, -0.81e-6, 0.0, 5.3e-6, 4.6e-6, 0.4)
    prof = CellProfile(r, cell, 0.0)
    _, _, r0, r1, c0, c1 = r._patch(cell)
    fitter = CentreFitter(r)
    M, Mx, My = fitter._maps(prof, cell.x, cell.y, (r0, r1, c0, c1))
    h = 1e-3 * r.p

    def at(dx, dy):
        return prof.evaluate(r, CellState(cell.x + dx, cell.y + dy, 0.0, cell.a, cell.b, cell.angle), (0.0, 0.0), r0, r1, c0, c1)
    assert np.allclose(M, at(0.0, 0.0), atol=1e-12)
    scale = np.abs(Mx).max()
    assert np.allclose(Mx, (at(h, 0.0) - at(-h, 0.0)) / (2 * h), atol=1e-5 * scale)
    assert np.allclose(My, (at(0.0, h) - at(0.0, -h)) / (2 * h), atol=1e-5 * scale)

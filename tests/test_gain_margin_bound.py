"""The widest plant-gain interval any LTI controller stabilises (components/control/gain_margin_bound.py).

Checked against the closed form on the delayed saddle, against a controller built to reach
it (its interval measured from the closed loop's roots), against searches over controllers
and the project's own designs (never above it), and against the asymptotic sampling zero
of a relative-degree-3 plant (Astrom, Hagander & Sternby, Automatica 20, 1984).
"""
import math

import numpy as np
import pytest
from numpy.polynomial import polynomial as npoly
from scipy.optimize import minimize

from components.control.design_plant import PlantDesign, closed_loop_matrix, lqg_gain, saddle_actuator_model
from components.control.gain_margin_bound import (GAIN_RATIO_30, design_gain_ratio_sup, max_strain_rate_bound,
                                                  plant_blaschke, sampled_plant, zeros_and_poles)
from components.control.tuning import _gain_margin, _um

BARE = PlantDesign(frame_period=1 / 60, latency=1 / 60, plant_gain=-187e-6, tau_valve=0.0, tau_hydraulic=0.0)


def gain_interval(den, num) -> tuple[float, float]:
    """(k1, k2) around k = 1 where den(lam) + k num(lam) has no root in |lam| <= 1 (ascending
    coefficients), from the gains at which a root crosses the unit circle."""
    assert np.all(np.abs(npoly.polyroots(npoly.polyadd(den, num))) > 1.0), "unstable at k = 1"
    th = np.linspace(0.0, math.pi, 4001)
    lam = np.exp(1j * th)
    ratio = npoly.polyval(lam, den) / npoly.polyval(lam, num)
    im = ratio.imag
    cross = np.nonzero(np.sign(im[:-1]) != np.sign(im[1:]))[0]
    w = im[cross] / (im[cross] - im[cross + 1])
    ks = -(ratio.real[cross] * (1 - w) + ratio.real[cross + 1] * w)
    ks = np.concatenate([ks, -ratio.real[[0, -1]]])
    k1 = max((k for k in ks if 0.0 < k < 1.0), default=0.0)
    k2 = min((k for k in ks if k > 1.0), default=math.inf)
    return k1, k2


def saddle_loop(eT: float, ctrl_num, ctrl_den):
    """(den, num) of 1 + k P C for P = lam^2/(1 - a lam) and C = ctrl_num/ctrl_den (in lam)."""
    return npoly.polymul([1.0, -math.exp(eT)], ctrl_den), npoly.polymul([0.0, 0.0, 1.0], ctrl_num)


@pytest.mark.parametrize("eT", [0.2, 0.5, 0.9, 1.3])
def test_one_frame_of_latency_on_the_bare_saddle_allows_a_gain_ratio_of_coth_squared(eT):
    d = BARE.with_(strain_rate=eT * 60)
    assert design_gain_ratio_sup(d) == pytest.approx(1.0 / math.tanh(eT) ** 2, rel=1e-9)
    # two frames of latency: three steps of relative degree, coth(3 e T / 2)^2
    assert design_gain_ratio_sup(d.with_(latency=2 / 60)) == pytest.approx(1.0 / math.tanh(1.5 * eT) ** 2, rel=1e-9)


def test_plus_minus_30_percent_needs_e_T_below_0_937_at_every_frame_rate():
    for fps in (15.0, 60.0, 1000.0):
        e = max_strain_rate_bound(BARE.with_(frame_period=1 / fps, latency=1 / fps))
        assert e / fps == pytest.approx(math.atanh(math.sqrt(0.7 / 1.3)), rel=2e-4)


def interpolating_controller(eT: float, K: float):
    """C = 4 c / q(lam) on P = lam^2/(1 - a lam): phi = c lam^2 (psi constant) in the derivation
    gives T = 4 c lam^2 / ((K-1)(1 - c lam^2)^2), q = ((K-1)(1 - c lam^2)^2 - 4 c lam^2) / (1 - a lam)."""
    r = (math.sqrt(K) - 1.0) / (math.sqrt(K) + 1.0)
    c = r * math.exp(2.0 * eT)
    num = (K - 1.0) * npoly.polypow([1.0, 0.0, -c], 2) - np.array([0.0, 0.0, 4.0 * c, 0.0, 0.0])
    q, rem = npoly.polydiv(num, [1.0, -math.exp(eT)])
    assert np.allclose(rem, 0.0, atol=1e-9)              # T(lam_p) = 1: the saddle's pole cancels
    return np.array([4.0 * c]), q


@pytest.mark.parametrize("eT", [0.3, 0.833])
def test_a_controller_built_from_the_interpolation_reaches_the_bound(eT):
    K_sup = 1.0 / math.tanh(eT) ** 2
    k1, k2 = gain_interval(*saddle_loop(eT, *interpolating_controller(eT, 0.97 * K_sup)))
    assert 0.97 * K_sup * (1 - 2e-3) < k2 / k1 < K_sup
    # half way: it holds at least [1, K], and still no more than the bound
    K = 0.5 * (1.0 + K_sup)
    k1, k2 = gain_interval(*saddle_loop(eT, *interpolating_controller(eT, K)))
    assert k1 <= 1.0 + 1e-3 and k2 >= K * (1 - 1e-3) and k2 / k1 < K_sup


def _ratio(eT, num, den) -> float:
    d, n = saddle_loop(eT, num, den)
    if not np.all(np.abs(npoly.polyroots(npoly.polyadd(d, n))) > 1.0):
        return 1.0                                        # unstable at k = 1: no interval
    k1, k2 = gain_interval(d, n)
    return k2 / k1 if k1 > 0 else 1.0


@pytest.mark.slow
def test_no_searched_controller_exceeds_the_bound():
    """A dense grid over delayed PD laws C = g0 + g1 lam, and Nelder-Mead over third-order
    controllers (b0 + b1 lam) / (q0 + q1 lam + q2 lam^2 + q3 lam^3) started from perturbed
    interpolating ones, each maximising the measured gain ratio: all below the bound, the
    optimised ones within 1 % of it (slow: 3.4 s at load 5)."""
    eT = 0.6
    K_sup = 1.0 / math.tanh(eT) ** 2
    pd = max(_ratio(eT, [g0, g1], [1.0]) for g0 in np.linspace(0.0, 3.0, 21) for g1 in np.linspace(-2.0, 1.0, 21))
    assert 1.0 < pd < K_sup
    num0, q0 = interpolating_controller(eT, 0.5 * (1.0 + K_sup))
    rng = np.random.default_rng(3)
    best = 1.0
    for _ in range(2):
        p0 = np.concatenate([num0, [0.0], q0]) * (1.0 + 0.05 * rng.standard_normal(6))
        res = minimize(lambda p: -math.log(_ratio(eT, p[:2], p[2:])), p0, method="Nelder-Mead",
                       options=dict(maxfev=200, xatol=1e-6, fatol=1e-8))
        best = max(best, _ratio(eT, res.x[:2], res.x[2:]))
    assert 0.97 * K_sup < best < K_sup            # 3.439 against 3.467


def test_the_projects_designs_stay_below_the_bound():
    """The predictor LQG (Kalman filter, command buffer) on the commissioned-like design model
    (0.1 ms valve): its gain margin [f_lo, f_hi] (closed-loop eigenvalues) has f_hi / f_lo <= K_sup."""
    base = PlantDesign(frame_period=1 / 60, latency=1 / 60, plant_gain=-187e-6, tau_valve=1.07e-4,
                       tau_hydraulic=0.0, sigma_meas=0.3e-6)
    for e, u_ref in ((30.0, 0.05), (45.0, 0.5)):
        d = _um(base.with_(strain_rate=e))
        K_sup = design_gain_ratio_sup(d)
        K = lqg_gain(d, x_weight=1.0, u_weight=1.0 / u_ref ** 2)
        lo, hi = _gain_margin(lambda f: max(abs(np.linalg.eigvals(closed_loop_matrix(d, "lqg", None, f, lqr_K=K))))
                              < 1.0)
        assert 1.0 < hi / lo <= K_sup


def test_a_sampling_zero_outside_the_circle_enters_as_its_blaschke_factor():
    """Saddle behind two equal lags sampled fast (T = tau / 40): relative degree 3, so the
    ZOH adds the sampling zeros -> -2 -+ sqrt 3; the one at -3.73 is outside the circle and
    multiplies B by (lam_p - lam_i)/(1 - lam_i lam_p), lam_i = 1/zeta."""
    tau, T, e = 4e-3, 1e-4, 50.0
    A, B = saddle_actuator_model(e, 1.0, (tau, tau))
    F, Gu, H = sampled_plant(A, B, T, T)
    zeros, _, rel = zeros_and_poles(F, Gu, H)
    assert rel == 2                                       # the ZOH's step and the frame of latency
    outside = zeros[np.abs(zeros) > 1.0]
    assert len(outside) == 1 and outside[0].real == pytest.approx(-(2.0 + math.sqrt(3.0)), rel=0.02)
    lam_p, lam_i = math.exp(-e * T), 1.0 / outside[0].real
    expected = lam_p ** 2 * (lam_p - lam_i) / (1.0 - lam_i * lam_p)
    assert abs(plant_blaschke(F, Gu, H)) == pytest.approx(abs(expected), rel=1e-6)
    assert abs(expected) < lam_p ** 2                     # the zero shrinks the bound
    # and the asymptotic zero alone predicts it to the zero's accuracy
    lam_a = -1.0 / (2.0 + math.sqrt(3.0))
    assert abs(plant_blaschke(F, Gu, H)) == pytest.approx(lam_p ** 2 * abs((lam_p - lam_a) / (1 - lam_a * lam_p)),
                                                         rel=0.01)


def test_the_gain_ratio_of_plus_minus_30_percent():
    assert GAIN_RATIO_30 == pytest.approx(1.857142857)

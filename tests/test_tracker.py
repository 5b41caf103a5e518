"""The tracker: exact saddle prediction, Kalman covariance = DARE, coasting, gating, loss."""
import math

import numpy as np
from scipy.linalg import solve_discrete_are

from components.control.design_plant import van_loan
from components.control.tracker import LinearKalman, LossReason, SaddleTracker, TrackerConfig, plain_x_model

E, T = 20.0, 1.0 / 60.0


def test_prediction_follows_the_saddle_exactly():
    # x(t) = xs + (x0 - xs) exp(e t): the offset from the stagnation point grows like exp(e t)
    A, B, Qc = plain_x_model(E, 0.0, 0.0)
    kf = LinearKalman(A, B, Qc, [[1.0, 0.0]], [[1e-12]], [3e-6, 1e-6], np.eye(2) * 1e-14)
    for _ in range(7):
        kf.predict(T)
    t = 7 * T
    assert math.isclose(kf.x[0], 1e-6 + 2e-6 * math.exp(E * t), rel_tol=1e-10)
    assert kf.x[1] == 1e-6


def test_steady_covariance_is_the_dare_solution():
    sigma, qp, qx = 0.3e-6, 1e-12, 1e-11
    A, B, Qc = plain_x_model(E, qp, qx)
    R = np.array([[sigma ** 2]])
    H = np.array([[1.0, 0.0]])
    kf = LinearKalman(A, B, Qc, H, R, [0.0, 0.0], np.diag([1e-10, 1e-8]))
    for _ in range(400):
        kf.predict(T)
        prior = kf.P.copy()
        kf.update([0.0])
    Phi, Qd = van_loan(A, Qc, T)
    P_dare = solve_discrete_are(Phi.T, H.T, Qd, R)
    np.testing.assert_allclose(prior, P_dare, rtol=1e-6)
    # Van Loan against a brute-force quadrature of int expm(As) Qc expm(A's) ds
    from scipy.linalg import expm
    s = np.linspace(0.0, T, 401)
    vals = np.array([expm(A * si) @ Qc @ expm(A * si).T for si in s])
    np.testing.assert_allclose(Qd, np.trapezoid(vals, s, axis=0), rtol=1e-4)


def _feed(tr, xs, found, e=E, t0=0.0):
    for k, (x, f) in enumerate(zip(xs, found)):
        tr.step(t0 + k * T, bool(f), x, 0.0, e)


def test_tracker_coasts_through_missed_frames_and_reacquires():
    tr = SaddleTracker(TrackerConfig(max_misses=5))
    x_true = [1e-6 * math.exp(E * k * T) for k in range(12)]   # xs = 0: pure saddle drift
    found = [1] * 6 + [0] * 3 + [1] * 3
    for k in range(9):
        tr.step(k * T, bool(found[k]), x_true[k], 0.0, E)
    assert tr.active and tr.misses == 3
    assert abs(tr.position[0] - x_true[8]) < 0.5e-6      # the coasted prediction
    used = tr.step(9 * T, True, x_true[9], 0.0, E)
    assert used and tr.misses == 0 and not tr.lost


def test_tracker_declares_the_cell_lost_after_too_many_misses():
    tr = SaddleTracker(TrackerConfig(max_misses=4))
    _feed(tr, [0.0] * 20, [1] * 5 + [0] * 15)
    assert tr.lost and tr.reason == LossReason.MISSED_FRAMES
    assert tr.misses == 5       # declared on the 5th consecutive miss, then frozen


def test_gate_rejects_a_far_measurement_as_clutter():
    tr = SaddleTracker()
    _feed(tr, [0.0] * 5, [1] * 5)
    used = tr.step(5 * T, True, 50e-6, 0.0, E)
    assert not used and tr.misses == 1


def test_tracker_reports_leaving_the_field_of_view():
    cfg = TrackerConfig(fov_half_x=20e-6, max_misses=100, sigma_lost=1.0)
    tr = SaddleTracker(cfg)
    x = [1e-6 * math.exp(E * k * T) for k in range(40)]
    _feed(tr, x, [1] * 40)
    assert tr.lost and tr.reason == LossReason.FIELD_OF_VIEW


def _arm_arrival(e, y0, frames):
    """An arrival along the inlet arm, slower than the saddle far out: dy/dt = -e y /
    sqrt(1 + (y/L)^2), L = 62 um (fits the recorded -v/y = 0.69, 0.81, 0.94 e at y = 65,
    50, 30 um of the 100 um cross slot; scenarios/results/envelope.md), integrated finely."""
    from scipy.integrate import solve_ivp
    L = 62e-6
    sol = solve_ivp(lambda t, y: -e * y / np.sqrt(1 + (y / L) ** 2), (0, frames[-1]), [y0],
                    t_eval=frames, rtol=1e-10, atol=1e-15)
    return sol.y[0]


def test_a_track_survives_the_arm_approach_by_restarting_y_or_by_starting_near_the_centre():
    """Started at y = 75 um the linear-saddle filter moves ys toward the arm and gates the
    cell out at the centre (issue 16: the envelope's capture loss); with the y axis restarted
    when only y fails the gate (the default), or with the track started within 25 um, it
    follows the cell to the centre."""
    e, T = 18.2, 1 / 60
    frames = np.arange(0, 0.4, T)
    y = _arm_arrival(e, 75e-6, frames)
    results = {}
    for half, reacquire in ((np.inf, False), (np.inf, True), (25e-6, False)):
        tr = SaddleTracker(TrackerConfig(acquire_half_y=half, reacquire_y=reacquire))
        for tk, yk in zip(frames, y):
            tr.step(tk, True, 0.0, yk, e)
            if tr.lost:
                break
        results[half, reacquire] = tr
    assert results[np.inf, False].lost and results[np.inf, False].reason == LossReason.MISSED_FRAMES
    for key in ((np.inf, True), (25e-6, False)):
        tr = results[key]
        assert not tr.lost and abs(tr.position[1] - y[-1]) < 1e-6 and abs(tr.ky.x[1]) < 1e-6, key
    assert results[np.inf, True].y_restarts >= 1


# ---- the covariance loss test on the physical error (a design-inflated filter) ----------------
E_TOP, T60, Q_DESIGN = 33.7, 1.0 / 60.0, 2e-8      # the main job's top level; a tuned row's q_position


def _design_tracker(sigma_lost=15e-6):
    """The x filter designed with the tuned rows' inflated position intensity, the physical
    intensities the config's (1e-12, 1e-11 m^2/s)."""
    cfg = TrackerConfig(sigma_meas=0.04e-6, sigma_lost=sigma_lost, max_misses=5)
    return SaddleTracker(cfg, x_model=lambda e: plain_x_model(e, Q_DESIGN, cfg.q_xs))


def test_one_missed_frame_does_not_lose_a_track_whose_filter_is_design_inflated():
    """Issue 16 / s12-b's finding: with q_position 2e-8 m^2/s one coasted 60 fps frame lifts the
    filter's own sigma to ~18 um > sigma_lost; the physical error after one frame is ~0.1 um."""
    tr = _design_tracker()
    _feed(tr, [0.0] * 30, [1] * 30, e=E_TOP)
    tr.step(30 * T, False, 0.0, 0.0, E_TOP)
    assert tr.position_sigma > 15e-6                       # the design filter's own sigma
    assert not tr.lost, tr.reason
    assert tr._physical_sigma() < 0.5 * 15e-6             # the bound (its offset variance is the design's)


def test_the_physical_coast_equals_the_filters_own_when_the_design_is_physical():
    """With the plain model (design = physical intensities) the loss test's sigma is the filter's
    own over a coast (van_loan on the model's A against the filter's discretisation, which is
    interpolated in ln e between exact nodes to LINEAR_TOL = 1e-4)."""
    tr = SaddleTracker(TrackerConfig(sigma_lost=1.0, max_misses=50))
    _feed(tr, [0.0] * 10, [1] * 10, e=E_TOP)
    for k in range(10, 16):
        tr.step(k * T, False, 0.0, 0.0, E_TOP)
        assert math.isclose(tr._physical_sigma(), tr.position_sigma, rel_tol=1e-4)


def test_the_physical_sigma_bounds_the_true_error_of_the_design_filter():
    """Monte Carlo: the saddle (x, xs) driven by the physical noise, filtered by the design-
    inflated filter; after 10 frames and 3 coasted ones the error's variance is within the
    physical bound, and the filter's own variance over-states it further (seed 3: RMS error
    1.9 um, bound 23 um, the filter's own 61 um: a bound, loose by the design posterior's offset
    variance it starts from)."""
    rng = np.random.default_rng(3)
    sm = 0.04e-6
    Phi, Qd = van_loan(np.array([[E, -E], [0.0, 0.0]]), np.diag([1e-12, 1e-11]), T)
    L = np.linalg.cholesky(Qd)
    errs, bounds, own = [], [], []
    for _ in range(300):
        tr = _design_tracker(sigma_lost=1.0)
        w = np.full(2, rng.normal(0.0, 1e-6))              # at rest on the stagnation point
        for k in range(13):
            tr.step(k * T, k < 10, w[0] + sm * rng.standard_normal(), 0.0, E)
            if k < 12:
                w = Phi @ w + L @ rng.standard_normal(2)
        errs.append(tr.position[0] - w[0])
        bounds.append(tr._physical_sigma() ** 2)
        own.append(tr.kx.variance(0))
    var, bound = float(np.mean(np.square(errs))), float(np.median(bounds))
    assert var <= 1.3 * bound, (var, bound)                # 300 samples: chi2 99.9 % within 1.3x
    assert np.median(own) > 2.0 * bound, (np.median(own), bound)

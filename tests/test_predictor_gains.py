"""The predictor LQG's gains designed a block of keys at a time (issue 14, speed): the stacked
doubling solution of the DARE against SciPy's solve_discrete_are and the equation itself, the
stacked gains against lqr_gain_undelayed per design, and the controller's block of keys against
the per-key design it replaced."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import solve_discrete_are

from components.control.controller import LQG_KEYS, TrackerController
from components.control.design_plant import PlantDesign, lqr_gain_undelayed, saddle_actuator_model, zoh
from components.control.predictor_gains import solve_dare_stacked, undelayed_gains

T = 1 / 60
LAGS = [dict(tau_valve=1.07e-4, tau_hydraulic=0.0), dict(tau_valve=2e-3, tau_hydraulic=5e-3),
        dict(valve_fn=300.0, valve_zeta=0.3, tau_hydraulic=5e-3), dict(tau_valve=0.0, tau_hydraulic=0.0)]


def _designs(lags, n=12):
    """The main job's range of the LQG (e T = 0.05 .. 0.6, G ~ e^-0.8, in um/V)."""
    return [PlantDesign(strain_rate=e, frame_period=T, latency=T, plant_gain=-20.0 * (e / 20.0) ** -0.8, **lags)
            for e in np.exp(np.linspace(math.log(3.0), math.log(36.0), n))]


def _residual(X, A, B, Q, R):
    BX = B.T @ X
    return X - (A.T @ X @ A - A.T @ X @ B @ np.linalg.solve(R + BX @ B, BX @ A) + Q)


@pytest.mark.parametrize("lags", LAGS)
def test_the_stacked_dare_solves_the_equation_and_equals_scipys(lags):
    """Every member: the DARE's residual below 1e-13 of X (SciPy's own is up to ~1e-11) and X
    within SciPy's accuracy of SciPy's solution, with weights 1/u_ref^2 from 0.1 to 5 V."""
    ds = _designs(lags)
    A, B = (np.array(M) for M in zip(*(zoh(*saddle_actuator_model(d.strain_rate, d.plant_gain, d.lags), T)
                                       for d in ds)))
    n = A.shape[1]
    Q = np.eye(n) * 1e-21
    Q[0, 0] += 1.0
    R = 1.0 / np.geomspace(0.1, 5.0, len(ds)).reshape(-1, 1, 1) ** 2
    X = solve_dare_stacked(A, B, np.broadcast_to(Q, A.shape), R)
    for i in range(len(ds)):
        ref = solve_discrete_are(A[i], B[i], Q, R[i])
        scale = np.abs(ref).max()
        assert np.abs(_residual(X[i], A[i], B[i], Q, R[i])).max() <= 1e-13 * scale
        assert np.abs(X[i] - ref).max() <= max(1e-9, 10 * np.abs(_residual(ref, A[i], B[i], Q, R[i])).max() / scale) * scale


@pytest.mark.parametrize("lags", LAGS)
def test_the_stacked_gains_equal_lqr_gain_undelayed(lags):
    ds = _designs(lags)
    u_weights = 1.0 / np.geomspace(0.2, 3.0, len(ds)) ** 2
    K = undelayed_gains(ds, 1.0, u_weights)
    for d, w, K_i in zip(ds, u_weights, K):
        ref = lqr_gain_undelayed(d, x_weight=1.0, u_weight=w)
        assert np.abs(K_i - ref).max() <= 1e-9 * np.abs(ref).max()


def test_an_unstabilisable_member_raises():
    """A saddle the command cannot reach (B = 0) has no stabilising solution: the iteration
    diverges or does not converge, and says so instead of returning a gain."""
    A = np.array([[[1.5, 0.0], [0.0, 0.5]], [[1.2, -0.1], [0.0, 0.5]]])
    B = np.array([[[0.0], [0.0]], [[0.0], [0.4]]])
    Q = np.broadcast_to(np.diag([1.0, 1e-21]), A.shape)
    with pytest.raises(np.linalg.LinAlgError):
        solve_dare_stacked(A, B, Q, np.ones((2, 1, 1)))


def test_the_controllers_block_of_keys_equals_the_per_key_design():
    """One miss designs the key's whole block (the keys b LQG_KEYS .. (b + 1) LQG_KEYS - 1): each
    key's gain equals lqr_gain_undelayed at the key's e with the schedule's u_ref there (the
    design the controller made per key until session 13); a key of the next block designs it."""
    rows = [dict(strain_rate=5.0, u_ref=0.5, q_bias=1e-11, q_position=1e-12),
            dict(strain_rate=40.0, u_ref=2.0, q_bias=1e-11, q_position=1e-12)]
    ctl = TrackerController(name="ctl", law="lqg", frame_rate=60.0, lqg_schedule=rows, plant_gain=-1.2e-4,
                            plant_gain_schedule=[{"strain_rate": 10.0, "plant_gain": -1.2e-4},
                                                 {"strain_rate": 50.0, "plant_gain": -0.4e-4}],
                            tau_valve=1e-4, tau_hydraulic=0.0)
    key = round(math.log(17.0) / 0.02)
    ctl._lqg(17.0)
    b = key // LQG_KEYS
    assert sorted(ctl._lqg_cache) == list(range(b * LQG_KEYS, (b + 1) * LQG_KEYS))
    for k in ctl._lqg_cache:
        e_k = math.exp(k * 0.02)
        u_ref = ctl._scheduled(e_k)[0]
        d = ctl._design(e_k, ctl.p.latency)
        ref = lqr_gain_undelayed(d.with_(plant_gain=d.plant_gain * 1e6), x_weight=1.0 / (ctl.p.lqr_x_ref * 1e6) ** 2,
                                 u_weight=1.0 / u_ref ** 2)
        ref[0, 0] *= 1e6
        K, u, row = ctl._lqg_cache[k]
        assert u == u_ref and row == K[0].tolist()
        assert np.abs(K - ref).max() <= 1e-9 * np.abs(ref).max()
    ctl._lqg(math.exp((b + 1) * LQG_KEYS * 0.02))
    assert len(ctl._lqg_cache) == 2 * LQG_KEYS

"""The predictor (LQG) law and the frame-delay theory: issue 16's theory tests.

* a state predictor that uses the command history removes the one-frame delay: with a
  perfect model the loop holds e T = 2 (P control with a hold cannot pass ln 2);
* the P-with-hold bound e T = ln 2 is reproduced by the baseline law in a simulated loop;
* the project's PID is not bound by ln 2 (it acts on a filter that knows the saddle), so the
  old test's premise was false;
* the predictor law, written as a gain on the delay-augmented state, equals the DARE
  solution on that augmented model (an independent calculation);
* the command limit is never exceeded and the loop recovers from saturation;
* the noise-aware weight choice meets its own constraints, checked by simulation.
"""
import math

import numpy as np
import pytest

from components.control.controller import TrackerController
from components.control.design_plant import (PlantDesign, closed_loop_matrix, lqg_gain, lqr_gain,
                                             noise_response, spectral_radius)
from components.control.tuning import RobustPID, choose_lqg_weight, simulate_linear_loop

T = 1.0 / 60.0
G = 20e-6
NO_LAGS = dict(tau_valve=0.0, tau_hydraulic=0.0)


def _controller(law, **kw):
    base = dict(law=law, frame_rate=60.0, latency=T, plant_gain=G, fill_time=0.0, inject_time=0.0,
                hold_time=0.5, levels=[{"q": "2 uL/min", "hold": "100 s"}])
    base.update(kw)
    return TrackerController(name="ctl", **base)


def _held_rms(r, t_from=1.0):
    held = r["t"] > t_from
    return float(np.sqrt(np.mean(r["x"][held] ** 2)))


def test_predictor_removes_the_one_frame_delay_at_eT_2():
    e = 2.0 / T                                   # e T = 2: the saddle grows 7.4x per frame
    design = PlantDesign(strain_rate=e, sigma_meas=1e-9, **NO_LAGS)
    assert spectral_radius(closed_loop_matrix(design, "lqg")) < 1.0
    kw = dict(sigma_meas=1e-9, gain_error=0.0, q_bias=1e-13, **NO_LAGS)
    run = lambda law: simulate_linear_loop(_controller(law, **kw), e, 3.0, plant_gain=G, lags=(),
                                           x0=1e-9, y0=1e-9, sigma=1e-9, seed=1)
    r = run("lqg")
    assert not r["lost"].any()
    assert _held_rms(r) < 1e-6                     # held within a micrometre at e T = 2
    assert run("pid")["lost"][-1] == 1.0           # the baseline cannot: e T > ln 2


def test_predictor_gain_equals_the_dare_on_the_delay_augmented_model():
    # K_w P_pred (undelayed DARE + predictor) against the DARE of the augmented model, with
    # an integer and a fractional delay and the actuator lags
    for latency in (T, 2.0 * T):
        d = PlantDesign(strain_rate=30.0, latency=latency, plant_gain=G * 1e6)
        np.testing.assert_allclose(lqg_gain(d), lqr_gain(d), rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("eT, holds", [(0.6, True), (0.75, False)])
def test_p_with_hold_reaches_ln2_and_no_further(eT, holds):
    # P on the position seen one frame late, command held: stable iff 1 < kp < 1/(a-1),
    # a = exp(e T) (Jury); the window is empty beyond e T = ln 2 = 0.693
    a = math.exp(eT)
    kps = [0.5 * (1.0 + 1.0 / (a - 1.0))] if holds else [1.05, 1.2, 1.5, 2.0, 3.0]
    for kp in kps:
        sched = [{"strain_rate": 1.0, "kp": kp, "ki": 0.0, "kd": 0.0}]
        ctl = _controller("pid", pid_schedule=sched, sigma_meas=1e-9, delta_max=100.0, **NO_LAGS)
        r = simulate_linear_loop(ctl, eT / T, 4.0, plant_gain=G, lags=(), x0=1e-8, y0=1e-9,
                                 sigma=1e-9, seed=2)
        assert (not r["lost"].any()) == holds, kp


def test_the_projects_pid_is_not_bound_by_ln2():
    # the premise of the old test ("lags only make it worse than the P bound") was false:
    # the PID acts on the saddle filter's estimate (x and the velocity e (x - xs)) and
    # holds e T = 1.0 > ln 2 with no lags and a known gain
    design = PlantDesign(strain_rate=1.0 / T, sigma_meas=1e-9, **NO_LAGS)
    _, radius = RobustPID(design, gain_factors=(1.0,)).best()
    assert radius < 1.0


def test_constrained_law_never_exceeds_the_limit_and_recovers_from_saturation():
    # the offset needs 0.075 V of the 0.15 V; the 2 um start (grown while the track is
    # confirmed) asks for more than the limit for many frames
    e, limit = 10.0, 0.15
    ctl = _controller("lqg", delta_max=limit, lqg_u_ref=0.05)
    r = simulate_linear_loop(ctl, e, 4.0, plant_gain=G, x0=2e-6, offset=1.5e-6, seed=4)
    assert np.all(np.abs(r["delta"]) <= limit + 1e-12)
    assert np.sum(np.abs(r["delta"]) >= limit - 1e-12) >= 10       # it did saturate
    assert not r["lost"].any()
    assert _held_rms(r, 2.0) < 0.5e-6                               # and came back


def test_weight_choice_meets_its_noise_and_limit_constraints_in_simulation():
    e, limit = 15.0, 0.15
    design = PlantDesign(strain_rate=e, plant_gain=-215e-6, tau_valve=3e-3, tau_hydraulic=1e-3)
    w = choose_lqg_weight(design, limit)
    assert w["feasible"] and w["radius"] < 1.0 and 3.0 * w["u_rms"] < limit
    # the predicted stationary position RMS against a long simulated run with that weight
    ctl = _controller("lqg", plant_gain=-215e-6, tau_valve=3e-3, tau_hydraulic=1e-3, delta_max=limit)
    r = simulate_linear_loop(ctl, e, 30.0, plant_gain=-215e-6, lags=(3e-3, 1e-3), x0=0.5e-6, seed=5)
    um = design.with_(plant_gain=-215.0, sigma_meas=0.3, q_position=1.0, q_bias=10.0)
    K = lqg_gain(um, x_weight=1.0, u_weight=1.0 / ctl._lqg(e)[1] ** 2)
    # the simulated plant has no velocity noise of its own: only the centroid noise drives it
    nominal = noise_response(um.with_(q_position=0.0), "lqg", lqr_K=K, kalman_design=um)
    assert _held_rms(r, 3.0) == pytest.approx(nominal["x_rms"] * 1e-6, rel=0.25)


def test_one_commissioned_gain_loses_the_cell_where_the_gain_schedule_holds():
    # the two-way plant's G falls with the flow (~e^-0.8); at e = 37 1/s it is 0.57 x the
    # first level's G, below the robust design's gain margin (0.7): the loop with the one G
    # of the first level is lost, the same law with G scheduled in e holds (isolating run:
    # linear saddle, the plant's 0.1 ms valve lag, rendered-camera-sized noise)
    G0, e = -187e-6, 37.4
    sched = [{"strain_rate": 10.0, "plant_gain": -308e-6}, {"strain_rate": 60.0, "plant_gain": -72.1e-6}]
    G_true = -308e-6 * (e / 10.0) ** (math.log(72.1 / 308) / math.log(6.0))
    kw = dict(plant_gain=G0, tau_valve=0.1e-3, tau_hydraulic=0.0, delta_max=0.15,
              tuning="scenarios/tuned/hold_and_ramp.yaml")
    run = lambda **extra: simulate_linear_loop(_controller("lqg", **kw, **extra), e, 4.0, plant_gain=G_true,
                                               lags=(0.1e-3,), x0=1e-6, y0=1e-6, sigma=0.3e-6, seed=1)
    assert run()["lost"].any()
    r = run(plant_gain_schedule=sched)
    assert not r["lost"].any() and _held_rms(r) < 1.5e-6


def test_the_cached_lqg_gain_does_not_depend_on_the_e_that_filled_its_key():
    """The gain is cached per 2 % of e; its design and its scheduled weight are both taken at the
    key's e, so a climb and a descent through the same key get the same gain (with the weight at
    the frame's own e they differed wherever the schedule's u_ref varies within the key)."""
    rows = [dict(strain_rate=5.0, u_ref=0.5, q_bias=1e-11, q_position=1e-12),
            dict(strain_rate=40.0, u_ref=2.0, q_bias=1e-11, q_position=1e-12)]
    e_key = math.exp(round(math.log(20.0) / 0.02) * 0.02)
    up, down = _controller("lqg", lqg_schedule=rows), _controller("lqg", lqg_schedule=rows)
    K_up, u_up, _ = up._lqg(e_key * 1.009)
    K_down, u_down, _ = down._lqg(e_key / 1.009)
    assert u_up == u_down and np.array_equal(K_up, K_down)

"""The 500 and 1000 fps control of the tuned file (issue 16, session 11): LQG below the switch,
the robust law above it.

* the LQG the controller builds at 500 fps (no LQG schedule at that frame period: the weight of
  :func:`components.control.tuning.choose_lqg_weight`, the design's filter) is stable for the
  true/model gain 0.7 and 1.3 at the tuning file's switch ``robust_above``, and at 261 1/s
  (e T 0.52) no command weight of the grid keeps the 0.7 case stable: the mechanism of the
  device's loss there (scenarios/results/envelope.md, session 11, s11-d), so the robust law
  must hold the levels above the switch;
* the committed 500 / 1000 fps robust schedules, as RobustLaw interpolates them, closed around
  the exactly sampled delayed saddle + valve lag in state space, are stable for 0.7 and 1.3 at
  every row up to the robust limit and at every log-midpoint between them;
* (slow) on the linear delayed saddle at 500 fps, captured at 50 1/s and climbing to 350 1/s
  (e T 0.7), the scheduled law holds 0.7 and 1.3, where the LQG loses the 0.7 case.
"""
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from components.control.controller import TrackerController
from components.control.design_plant import PlantDesign, lqg_gain, noise_response
from components.control.tuning import LQG_U_RATIOS, _um, choose_lqg_weight, simulate_linear_loop
from robust_loop import robust_loop_radius

ROOT = Path(__file__).resolve().parents[1]
TUNED = ROOT / "scenarios" / "tuned" / "hold_and_ramp.yaml"
G = -1.66e-5            # the commissioned gain's order at 500 fps, 261 1/s [m/V]
LAGS = (1.07e-4,)       # the commissioned valve lag [s]
DELTA_MAX = 0.15        # the device's command limit [V]


def _tuned():
    return yaml.safe_load(TUNED.read_text())


def _lqg_design(fps, e):
    T = 1.0 / fps
    return PlantDesign(strain_rate=e, frame_period=T, latency=T, plant_gain=G, tau_valve=LAGS[0], tau_hydraulic=0.0)


def _lqg_radius(d, u_ref, k):
    du = _um(d)
    K = lqg_gain(du, x_weight=1.0, u_weight=1.0 / u_ref ** 2)
    return noise_response(du, "lqg", None, k, lqr_K=K)["radius"]


@pytest.mark.parametrize("fps", ["500", "1000"])
def test_the_lqg_holds_both_gain_cases_at_the_switch(fps):
    e = float(_tuned()["controller"]["robust_above"][fps])
    d = _lqg_design(float(fps), e)
    u_ref = choose_lqg_weight(d, DELTA_MAX)["u_ref"]
    for k in (0.7, 1.3):
        assert _lqg_radius(d, u_ref, k) < 1.0, (fps, k)


def test_no_lqg_weight_holds_the_low_gain_case_at_500_fps_261_per_s():
    d = _lqg_design(500.0, 261.3)
    us = [r * 1e-6 / abs(G) for r in LQG_U_RATIOS]
    assert all(_lqg_radius(d, u, 0.7) > 1.0 for u in us)
    assert all(_lqg_radius(d, u, 0.75) < 1.0 for u in us[-6:])      # the cheap-control end holds 0.75
    assert all(_lqg_radius(d, u, 1.0) < 1.0 for u in us[-6:])


def _robust_radius(rows, T, e, k):
    """Spectral radius of the device's robust loop at e (tests/robust_loop.py)."""
    return robust_loop_radius(rows, T, e, k, LAGS)


@pytest.mark.parametrize("fps", ["500", "1000"])
def test_the_robust_schedule_holds_both_gain_cases_up_to_its_limit(fps):
    doc = _tuned()
    rows = doc["controller"]["robust_schedules"][fps]
    top = float(doc["limits"]["robust_max_strain_rate"][fps])
    T = 1.0 / float(fps)
    assert top * T > 0.7                                  # the schedule covers e T 0.7 (350 / 700 1/s)
    es = [r["strain_rate"] for r in rows if r["strain_rate"] <= top]
    es += [math.sqrt(a * b) for a, b in zip(es[:-1], es[1:])]
    for e in es:
        for k in (0.7, 1.3):
            assert _robust_radius(rows, T, e, k) < 1.0, (fps, e, k)
    # the test can fail: far outside the interval the same recursion diverges
    assert _robust_radius(rows, T, top, 0.5) > 1.0 or _robust_radius(rows, T, top, 2.0) > 1.0


def _controller(law, fps):
    T = 1.0 / fps
    return TrackerController(name="ctl", law=law, frame_rate=fps, latency=T, plant_gain=G, tau_valve=LAGS[0],
                             tau_hydraulic=0.0, delta_max=DELTA_MAX, tuning=str(TUNED), fill_time=0.0,
                             inject_time=0.0, hold_time=0.5, levels=[{"q": "2 uL/min", "hold": "100 s"}])


def _climb(t):
    """e [1/s]: capture at 50 (e T 0.1) until 0.5 s, then up at 500 1/s^2 to 350 (e T 0.7): from rest
    at e T 0.7 the saddle outgrows the command limit before the track is confirmed."""
    return 50.0 if t < 0.5 else min(350.0, 50.0 + 500.0 * (t - 0.5))


@pytest.mark.slow
def test_the_scheduled_law_holds_both_gain_cases_at_500_fps_where_the_lqg_cannot():
    run = lambda law, f: simulate_linear_loop(_controller(law, 500.0), _climb, 3.5, plant_gain=f * G, lags=LAGS,
                                              x0=0.3e-6, y0=1e-6, offset=0.2e-6, sigma=0.02e-6, seed=3)
    for f in (0.7, 1.3):
        r = run("scheduled", f)
        assert not r["lost"].any(), f
        held = r["t"] > 2.5                                           # at 350 1/s, robust law
        assert float(np.sqrt(np.mean(r["x"][held] ** 2))) < 0.5e-6, f
        assert abs(float(np.mean(r["x"][held]))) < 0.1e-6, f          # the offset b trimmed
    assert run("lqg", 0.7)["lost"].any()

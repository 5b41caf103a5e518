"""The robust fixed-order law (issue 16): margins, anti-windup, the committed schedule.

* the committed 60 fps schedule, as the device's RobustLaw interpolates it, closed around the
  exactly sampled delayed plant in state space (not the design's polynomials) with the delay
  the device's frames have (T - t_exp / 2: the camera reports the exposure midpoint, the
  command acts at the next frame; t_exp from the camera catalogue), is stable for the
  true/model gain 0.7 and 1.3 at every row up to its robust limit and at every log-midpoint
  between them (the interpolated design), unstable just outside its computed interval, and
  not robust at the top with the delay T it was designed for before session 12;
* the exact periodic loop with the valves' DAC latch (the command of frame k acts at the
  drive's next 1 kHz update, 0 / 1/3 / 2/3 ms after the frame instant at 60 fps) is the LTI
  loop when the latch delays are 0, and with them moves the committed rows' 1.3 edge (the
  latch is a real delay of the loop); the design searched for several delays at once
  (``design(latencies=...)``) is robust at each of them where its start, s12-d's row, is not;
* the committed 60 fps rows hold 0.7 and 1.3 on that periodic loop (the loop the device runs once
  the camera images the exposure midpoint, s13-a) at every row from 40 1/s to the robust limit and
  every midpoint, where the rows designed for the frame's age alone lose 1.3 at 49 1/s;
* in closed loop with the TrackerController on the linear delayed saddle, the robust law
  holds the gain factors 0.7 and 1.3 at e T = 0.7 (42 1/s at 60 fps), where the shipped
  LQG schedule loses one of them;
* the scheduled law (LQG below the tuning file's switch, robust above) hands over without a
  jump in the command and holds 0.7 and 1.3 on a ramp through the switch, where the LQG alone
  loses them;
* the command never exceeds +-delta_max, the loop recovers from saturation, and the law has
  no state that can wind up (its command depends only on the last few measured positions
  and applied commands).
"""
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from components.control.controller import TrackerController
from components.control.design_plant import PlantDesign
from components.control.robust_law import RobustLaw, design, gain_interval, pad, plant_polynomials
from components.control.tuning import simulate_linear_loop
from robust_loop import latch_delays, periodic_radius, robust_loop_radius

ROOT = Path(__file__).resolve().parents[1]
TUNED = ROOT / "scenarios" / "tuned" / "hold_and_ramp.yaml"
T = 1.0 / 60.0
EXPOSURE = float(yaml.safe_load((ROOT / "components" / "data" / "cameras.yaml").read_text())
                 ["cameras"]["bench_60fps"]["exposure"])
D = T - 0.5 * EXPOSURE  # the age of the position a frame shows when its command acts (15.67 ms)
G = -1.87e-4            # the commissioned gain's order at the 60 fps levels [m/V]
LAGS = (1.07e-4,)       # the commissioned valve lag [s]
DAC_RATE = float(yaml.safe_load((ROOT / "components" / "data" / "drive_tue_dacs.yaml").read_text())
                 ["dac"]["update_rate"]["value"])      # the valves' DAC update rate [Hz]
S12D_ROWS = ROOT / "scenarios" / "results" / "envelope" / "s12d_tuned_k14.yaml"   # s12-d's [0.7, 1.4] rows


def _rows(fps="60"):
    return yaml.safe_load(TUNED.read_text())["controller"]["robust_schedules"][fps]


def _radius(rows, e, k, latency=D):
    """Spectral radius of the closed loop the device runs at e at 60 fps (tests/robust_loop.py)."""
    return robust_loop_radius(rows, T, e, k, LAGS, latency)


def test_the_schedule_holds_the_gain_interval_at_its_rows_and_between_them():
    top = float(yaml.safe_load(TUNED.read_text())["limits"]["robust_max_strain_rate"]["60"])
    rows = _rows()
    assert top * T > 0.84                              # robust rows reach e T 0.845 (the LQG schedule: 0.58)
    es = [r["strain_rate"] for r in rows if r["strain_rate"] <= top]
    es += [math.sqrt(a * b) for a, b in zip(es[:-1], es[1:])]
    for e in es:
        for k in (0.7, 1.3):
            assert _radius(rows, e, k) < 1.0, (e, k)
    # the test can fail: just outside the interval the same recursion diverges
    r = rows[len(rows) // 2]
    lo, hi = gain_interval(plant_polynomials(PlantDesign(strain_rate=r["strain_rate"], frame_period=T, latency=D,
                                                         tau_valve=LAGS[0], tau_hydraulic=0.0)),
                           r["coefficients"])
    assert 0.6 < lo <= 0.7 and 1.3 <= hi < 2.0
    assert _radius(rows, r["strain_rate"], 0.97 * lo) > 1.0
    assert _radius(rows, r["strain_rate"], 1.03 * hi) > 1.0
    # and with the delay of a whole frame the same rows lose the 1.3 case near the top (47-50 1/s)
    assert any(_radius(rows, e, 1.3, latency=T) > 1.0 for e in (47.0, 48.5, 50.0))


def test_the_latched_loop_is_the_lti_loop_without_the_latch_and_delays_it():
    taus = latch_delays(T, DAC_RATE)
    assert [round(v * 1e3, 4) for v in taus] == [0.0, 0.3333, 0.6667]
    rows = _rows()
    for e, k in ((30.0, 1.0), (45.0, 1.3), (50.0, 0.7)):
        assert abs(periodic_radius(rows, T, e, k, LAGS, D, [0.0] * 3) - _radius(rows, e, k)) < 1e-9
    # the latch is a delay: at 50 1/s the 1.3 case of s12-d's rows (designed for the frame's age
    # alone), stable without it, is not with it (s12-e)
    old = yaml.safe_load(S12D_ROWS.read_text())["controller"]["robust_schedules"]["60"]
    assert _radius(old, 50.0, 1.3) < 1.0 < periodic_radius(old, T, 50.0, 1.3, LAGS, D, taus)


def _periodic_holds(rows, e, ks=(0.7, 1.3)):
    taus = latch_delays(T, DAC_RATE)
    return all(periodic_radius(rows, T, e, k, LAGS, D, taus) < 1.0 for k in ks)


def test_the_60fps_rows_hold_the_gain_range_on_the_loop_with_the_dac_latch():
    """The loop the device runs (s13-a): the delayed saddle at the frame's age with each command
    acting at the drive's next 1 kHz DAC update (the exact periodic loop), true/model gain 0.7 and
    1.3, at every row from 40 1/s up to the schedule's robust limit and every log-midpoint (the
    interpolated design the controller runs).  The rows designed for the frame's age alone
    (s12-d's [0.7, 1.4] design) fail it near the top: the latch's 1/3 ms mean delay takes their
    1.3 edge below 1.3 at 49 1/s."""
    top = float(yaml.safe_load(TUNED.read_text())["limits"]["robust_max_strain_rate"]["60"])
    rows = _rows()
    es = [r["strain_rate"] for r in rows if 40.0 <= r["strain_rate"] <= top]
    assert es and top - max(es) < 0.01 and top >= 49.0
    es += [math.sqrt(a * b) for a, b in zip(es[:-1], es[1:])]
    for e in es:
        assert _periodic_holds(rows, e), e
    old = yaml.safe_load(S12D_ROWS.read_text())["controller"]["robust_schedules"]["60"]
    assert _radius(old, 49.0, 1.3) < 1.0 and not _periodic_holds(old, 49.0)


@pytest.mark.slow
def test_the_design_for_the_latch_delays_is_robust_at_each_of_them():
    e = 49.0
    d = PlantDesign(strain_rate=e, frame_period=T, latency=D, plant_gain=-7.2e-5, tau_valve=LAGS[0], tau_hydraulic=0.0)
    old = yaml.safe_load(S12D_ROWS.read_text())["controller"]["robust_schedules"]["60"]
    start = RobustLaw(old).coefficients(e)
    extra = [D + v for v in latch_delays(T, DAC_RATE)[1:]]
    assert robust_loop_radius([dict(strain_rate=e, coefficients=list(start))], T, e, 1.3, LAGS, extra[-1]) > 1.0
    r = design(d, 0.15, (0.7, 1.3), init=start, order=5, sigma_command=1e-7, latencies=extra)
    assert r["feasible"]
    row = [dict(strain_rate=e, coefficients=r["coefficients"])]
    for lat in [D] + extra:
        for k in (0.7, 1.3):
            assert robust_loop_radius(row, T, e, k, LAGS, lat) < 1.0, (lat, k)


@pytest.mark.slow
def test_the_design_for_a_faster_plant_e_is_robust_there():
    e, r_e = 50.0, 1.03
    d = PlantDesign(strain_rate=e, frame_period=T, latency=D, plant_gain=-7.2e-5, tau_valve=LAGS[0], tau_hydraulic=0.0)
    start = RobustLaw(yaml.safe_load(S12D_ROWS.read_text())["controller"]["robust_schedules"]["60"]).coefficients(e)
    on_plant = lambda c, k: gain_interval(plant_polynomials(d.with_(strain_rate=r_e * e)), c)[1] >= k
    assert not on_plant(start, 1.3)            # s12-d's row at 50 1/s loses 1.3 on a plant 3 % faster
    r = design(d, 0.15, (0.7, 1.3), init=start, order=5, sigma_command=1e-7, strain_rate_ratios=[r_e])
    assert r["feasible"] and on_plant(np.asarray(r["coefficients"]), 1.3)


def _controller(law, **kw):
    base = dict(law=law, frame_rate=60.0, latency=T, plant_gain=G, tau_valve=LAGS[0], tau_hydraulic=0.0,
                tuning=str(TUNED), fill_time=0.0, inject_time=0.0, hold_time=0.5,
                levels=[{"q": "2 uL/min", "hold": "100 s"}])
    base.update(kw)
    return TrackerController(name="ctl", **base)


@pytest.mark.slow
def test_the_robust_law_holds_both_gain_cases_where_the_lqg_cannot():
    e = 0.7 / T                                              # 42 1/s at 60 fps
    run = lambda law, f: simulate_linear_loop(_controller(law), e, 5.0, plant_gain=f * G, lags=LAGS, latency=D,
                                              substeps=50, x0=2.1e-6, y0=1e-6, offset=2e-6, sigma=0.3e-6, seed=3)
    for f in (0.7, 1.3):
        r = run("robust", f)
        assert not r["lost"].any(), f
        held = r["t"] > 2.0
        assert float(np.sqrt(np.mean(r["x"][held] ** 2))) < 3e-6, f      # noise gain ~4 x 0.3 um
        assert abs(float(np.mean(r["x"][held]))) < 0.5e-6, f             # the offset b trimmed
    assert any(run("lqg", f)["lost"].any() for f in (0.7, 1.3))


E_SWITCH = 30.0                                    # the tuning file's robust_above at 60 fps


def _ramp(t, t_up=2.0):
    """e [1/s]: 20 (e T 0.33, the LQG's range) until t_up, then up at 10 1/s^2 to 40 (e T 0.67)."""
    return 20.0 if t < t_up else min(40.0, 20.0 + 10.0 * (t - t_up))


def _through_the_switch(law, f, sigma, duration=6.0, t_up=2.0):
    ramp = lambda t: _ramp(t, t_up)
    r = simulate_linear_loop(_controller(law), ramp, duration, plant_gain=f * G, lags=LAGS, latency=D, substeps=50,
                             x0=2.1e-6, y0=1e-6, offset=2e-6, sigma=sigma, seed=3)
    k = int(np.argmax([ramp(t) >= E_SWITCH for t in r["t"] - T]))       # the first frame the robust law commands
    return r, k


def test_the_scheduled_law_hands_over_without_a_jump():
    # noise-free, true gain 0.7 x the model's: the command's change at the switch frame is
    # no larger than its change per frame on the ramp before it, and far below its level
    assert TrackerController(name="c", law="scheduled", frame_rate=60.0, tuning=str(TUNED))._robust_above == E_SWITCH
    r, k = _through_the_switch("scheduled", 0.7, 0.0, duration=2.5, t_up=1.0)
    step = np.abs(np.diff(r["delta"]))
    assert not r["lost"].any()
    assert step[k - 1] <= np.max(step[k - 11:k - 1])
    assert step[k - 1] < 1e-2 * abs(r["delta"][k - 1])
    assert np.max(np.abs(r["x"][k:])) < 0.2e-6 and abs(r["x"][-1]) < 0.02e-6     # the robust law keeps it, trims b


@pytest.mark.slow
def test_the_scheduled_law_holds_both_gain_cases_through_the_switch():
    for f in (0.7, 1.3):
        r, k = _through_the_switch("scheduled", f, 0.3e-6)
        assert not r["lost"].any(), f
        held = r["t"] > 4.5                                           # at 40 1/s, robust law
        assert float(np.sqrt(np.mean(r["x"][held] ** 2))) < 3e-6, f
        assert abs(float(np.mean(r["x"][held]))) < 0.5e-6, f
    assert any(_through_the_switch("lqg", f, 0.3e-6)[0]["lost"].any() for f in (0.7, 1.3))


def test_the_command_limit_holds_and_the_loop_recovers_from_saturation():
    # the stagnation point 2 um off: holding the cell at 0 needs G delta = -2 um, and
    # delta_max = 0.012 V allows 2.24 um, so the capture transient runs into the limit
    ctl = _controller("robust", delta_max=0.012, saturation_frames=1000)
    r = simulate_linear_loop(ctl, 20.0, 5.0, plant_gain=G, lags=LAGS, x0=2.2e-6, offset=2e-6, y0=1e-6,
                             sigma=0.05e-6, seed=1)
    assert np.max(np.abs(r["delta"])) <= 0.012 + 1e-12
    assert np.sum(np.abs(r["delta"]) >= 0.012 - 1e-12) >= 3            # it did saturate
    assert not r["lost"].any()
    assert np.max(np.abs(r["x"][r["t"] > 3.0])) < 0.5e-6               # and recovered, offset trimmed


def test_the_law_has_no_state_to_wind_up():
    # after different histories (one saturated for 200 frames) the same last measured
    # positions and applied commands give the same command
    rows = _rows()
    a, b = RobustLaw(rows), RobustLaw(rows)
    a.command(1e-6, 30.0, 0.0)
    b.command(-5e-6, 30.0, 3e-6)
    for i in range(200):
        a.command(2e-6 * math.sin(i), 30.0, 0.0)
        a.applied(3.7e-6)                      # held at the limit
        b.command(-1e-6, 30.0, 0.0)
        b.applied(-1e-6 * i)
    n = max(len(a.y), len(a.s)) + 1
    for i in range(n):
        y, s = 1e-7 * i, -2e-7 * i
        ua, ub = a.command(y, 30.0, 0.0), b.command(y, 30.0, 0.0)
        a.applied(s)
        b.applied(s)
    assert ua == pytest.approx(ub, rel=1e-12, abs=1e-18)


def test_a_lower_order_row_padded_with_zeros_is_the_same_controller():
    # a schedule may mix order-3 rows (padded to the top rows' order) with higher ones
    rows = [r for r in _rows("15") if len(r["coefficients"]) == 7][:3]
    assert len(rows) == 3
    padded = [dict(r, coefficients=list(pad(r["coefficients"], 5))) for r in rows]
    a, b = RobustLaw(rows), RobustLaw(padded)
    assert b.table.shape[1] == 11
    rng = np.random.default_rng(0)
    for y in 1e-6 * rng.standard_normal(40):
        ua, ub = a.command(y, 3.0, 1e-6), b.command(y, 3.0, 1e-6)
        assert ua == pytest.approx(ub, rel=1e-12, abs=1e-18)
        a.applied(ua)
        b.applied(ub)
    # and a schedule of order-3 and order-5 rows runs with the order-5 histories throughout
    law = RobustLaw(rows[:2] + [dict(strain_rate=r["strain_rate"], coefficients=r["coefficients"])
                                for r in _rows() if len(r["coefficients"]) == 11][-2:])
    for e in (3.0, 44.0, 47.0, 50.0):
        law.applied(law.command(1e-7, e, 0.0))
    assert len(law.y) == len(law.s) == 6


@pytest.mark.slow
def test_the_search_finds_a_design_holding_the_interval_from_the_pi_start():
    d = PlantDesign(strain_rate=0.5 / T, frame_period=T, latency=T, plant_gain=G, tau_valve=LAGS[0],
                    tau_hydraulic=0.0)
    r = design(d, delta_max=2.0)
    assert r["feasible"]
    lo, hi = r["gain_interval"]
    assert lo <= 0.7 and hi >= 1.3
    rows = [dict(strain_rate=d.strain_rate, coefficients=r["coefficients"])]
    assert _radius(rows, d.strain_rate, 0.7) < 1.0 and _radius(rows, d.strain_rate, 1.3) < 1.0


def test_bad_input_is_refused_naming_the_key(capsys):
    from cosim.cli import main
    from cosim.component import ParameterError

    with pytest.raises(ParameterError) as exc:
        TrackerController(name="ctl", law="robust", frame_rate=25.0, tuning=str(TUNED))   # no 25 fps schedule
    assert exc.value.key == "robust_schedule"
    with pytest.raises(ParameterError) as exc:
        TrackerController(name="ctl", law="scheduled", frame_rate=60.0)                 # no switch e
    assert exc.value.key == "robust_above"
    assert main(["tune-controller", str(ROOT / "scenarios" / "hold_and_ramp.yaml"), "--law", "mpc"]) == 2
    err = capsys.readouterr().err
    assert "--law" in err and len(err.strip().splitlines()) == 1

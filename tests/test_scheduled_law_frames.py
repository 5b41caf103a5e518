"""The scheduled law's robust recursion on the LQG's frames (issue 14, session 13).

While the LQG is in control the robust law's histories still run on the measured y and the
applied command (bumpless transfer), but its command is not formed: ``RobustLaw.observe``
keeps the histories, ``command`` forms the command on the robust law's own frames.  The
reference is the recursion as it ran before: the command formed on every frame and dropped on
the LQG's, the histories shifted by ``np.roll`` (written out below, independently of
``observe``).  Through the switch at 30 1/s, with the command limit active and missed frames (the LQG's),
the controller's every output must equal the reference's bit for bit.
"""

import math
from pathlib import Path

import numpy as np
import yaml

from components.control.controller import TrackerController
from components.control.robust_law import RobustLaw, controller_polynomials
from components.control.tuning import simulate_linear_loop

TUNED = Path(__file__).resolve().parents[1] / "scenarios" / "tuned" / "hold_and_ramp.yaml"
T = 1.0 / 60.0
G = -1.87e-4            # the commissioned gain's order at the 60 fps levels [m/V]
LAGS = (1.07e-4,)       # the commissioned valve lag [s]


class EveryFrame(RobustLaw):
    """The recursion as it ran before ``observe``: the command formed on every frame (on the
    LQG's frames at any e and dropped: the histories do not depend on e), histories by np.roll."""

    formed = 0

    def observe(self, y, s_last):
        self.command(y, math.exp(self.log_e[0]), s_last)

    def command(self, y, e, s_last):
        EveryFrame.formed += 1
        N, D = controller_polynomials(self.coefficients(e))
        if self.y is None:
            self.y = np.full(len(N), float(y))
            self.s = np.full(len(D) - 1, float(s_last))
        else:
            self.y = np.roll(self.y, 1)
            self.y[0] = y
        return float(-(N @ self.y) - D[1:] @ self.s)

    def applied(self, s):
        self.s = np.roll(self.s, 1)
        self.s[0] = s


def _controller(reference: bool):
    ctl = TrackerController(name="ctl", law="scheduled", frame_rate=60.0, latency=T, plant_gain=G,
                            tau_valve=LAGS[0], tau_hydraulic=0.0, tuning=str(TUNED), fill_time=0.0,
                            inject_time=0.0, hold_time=0.5, delta_max=0.02, saturation_frames=1000,
                            levels=[{"q": "2 uL/min", "hold": "100 s"}])
    if reference:
        ctl.robust = EveryFrame(ctl._robust_schedule)
    missed = {"n": 0}
    set_inputs = ctl.set_inputs

    def every_ninth_frame_missed(values):
        # a camera that drops frames below 25 1/s (the LQG's; not on its top rows, where one
        # missed frame lifts the filter's sigma above sigma_lost: i14_s12b, "one missed frame")
        missed["n"] += 1
        if missed["n"] % 9 == 0 and values["strain_rate"] < 25.0:
            values = dict(values, found=0.0)
        set_inputs(values)
    ctl.set_inputs = every_ninth_frame_missed
    return ctl


def _ramp(t):
    """e [1/s]: 20 (the LQG's) until 1.5 s, then up at 15 1/s^2 through the switch at 30 to 40."""
    return 20.0 if t < 1.5 else min(40.0, 20.0 + 15.0 * (t - 1.5))


def missed_frames(r):
    """The missed frames of a run (every ninth below 25 1/s)."""
    k = np.arange(1, len(r["t"]) + 1)
    e = np.array([_ramp(t - T) for t in r["t"]])
    return int(np.sum((k % 9 == 0) & (e < 25.0)))


def _run(reference: bool):
    ctl = _controller(reference)
    r = simulate_linear_loop(ctl, _ramp, 4.0, plant_gain=0.9 * G, lags=LAGS, latency=T, substeps=10,
                             x0=3e-6, y0=1e-6, offset=2e-6, sigma=0.1e-6, seed=4)
    return ctl, r


def test_the_robust_histories_kept_without_the_command_equal_the_recursion_run_every_frame():
    EveryFrame.formed = 0
    new, r_new = _run(False)
    ref, r_ref = _run(True)
    frames = len(r_ref["t"])
    # the run covers both laws, the command limit and missed frames
    robust = np.array([_ramp(t) >= new._robust_above for t in r_ref["t"]])
    assert 30 < robust.sum() < frames - 30
    assert np.sum(np.abs(r_ref["delta"]) >= 0.02 - 1e-12) >= 3
    assert EveryFrame.formed > robust.sum() + 30            # the reference formed commands on LQG frames
    assert not r_ref["lost"].any()
    assert missed_frames(r_ref) >= 10
    for k in r_ref:
        assert np.array_equal(np.asarray(r_new[k]).view(np.int64) if np.asarray(r_new[k]).dtype == float
                              else np.asarray(r_new[k]),
                              np.asarray(r_ref[k]).view(np.int64) if np.asarray(r_ref[k]).dtype == float
                              else np.asarray(r_ref[k])), k
    assert np.array_equal(new.robust.y, ref.robust.y) and np.array_equal(new.robust.s, ref.robust.s)


def test_observe_then_command_equals_command_on_every_frame():
    # order-3 and order-5 rows (the 60 fps schedule holds both): the histories n + 1 long
    rows = yaml.safe_load(TUNED.read_text())["controller"]["robust_schedules"]["60"]
    a, b = RobustLaw(rows), EveryFrame(rows)
    rng = np.random.default_rng(0)
    for i, (y, s) in enumerate(1e-6 * rng.standard_normal((60, 2))):
        e = 25.0 + 0.4 * i
        if i % 3:
            a.observe(y, 0.3e-6)
            b.command(y, e, 0.3e-6)
        else:
            assert a.command(y, e, 0.3e-6) == b.command(y, e, 0.3e-6)
        a.applied(s)
        b.applied(s)
        assert np.array_equal(a.y, b.y) and np.array_equal(a.s, b.s)
    assert len(a.y) == len(a.s) == (a.table.shape[1] + 1) // 2

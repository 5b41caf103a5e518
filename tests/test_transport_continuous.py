"""CellTransport's continuous form (issue 14): co-integrated by the hybrid master it follows
the exact saddle solution x(t) = xs + x0 exp(k int e), y = y0 exp(-k int e) for a strain rate
that varies nonlinearly in time, where the co-simulated exact step (inputs interpolated
linearly over a communication step) does not; its arm phase, release, time of flight and
hand-over are events located on the continuous solution."""
import math

import numpy as np
import pytest

from components.fluidics.transport import SADDLE, TRANSIT, CellTransport
from cosim.component import ContinuousComponent
from cosim.masters import MASTERS
from cosim.system import Connection, System
from cosim.variables import output, parameter

W = 100e-6
E0, E1, OMEGA = 8.0, 6.0, 25.0   # e(t) = E0 + E1 cos(OMEGA t) (1/s, 1/s, rad/s)


class Oscillating(ContinuousComponent):
    """e(t) = e0 + e1 c(t) from the harmonic pair dc/dt = -w s, ds/dt = w c (c(0) = 1)."""

    states = ("c", "s")
    variables = (parameter("e0", "1/s", E0, "mean", min=0.0, max=100.0),
                 parameter("e1", "1/s", E1, "amplitude", min=0.0, max=100.0),
                 parameter("w", "rad/s", OMEGA, "angular frequency", min=0.0, max=1e3),
                 output("e", "1/s", 0.0, "strain rate"))

    def initial_state(self):
        return np.array([1.0, 0.0])

    def derivatives(self, t, x, u):
        return np.array([-self.p.w * x[1], self.p.w * x[0]])

    def outputs(self, t, x, u):
        return np.array([self.p.e0 + self.p.e1 * x[0]])

    def casadi_form(self):
        import casadi as ca
        t, x, u = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("u", 0)
        return ca.Function("osc", [t, x, u], [ca.vertcat(-self.p.w * x[1], self.p.w * x[0]),
                                              ca.vertcat(self.p.e0 + self.p.e1 * x[0])])


def saddle_system(x0, y0):
    tr = CellTransport("transport", width=W, settling_velocity=0.0)
    tr.place(x0, y0, phase=SADDLE, t=0.0)
    return System({"source": Oscillating("source"), "transport": tr},
                  [Connection("source.e", "transport.strain_rate")])


def exact(t, x0, y0, k):
    strain = k * (E0 * t + E1 / OMEGA * np.sin(OMEGA * t))
    return x0 * np.exp(strain), y0 * np.exp(-strain)


def run_saddle(tol, co_simulate=()):
    x0, y0 = 1e-6, 40e-6
    system = saddle_system(x0, y0)
    tr = system.components["transport"]
    m = MASTERS["hybrid"](system, 0.05, tolerance=tol, co_simulate=co_simulate)
    trace = []
    m.run(0.25, on_step=lambda t: trace.append((t, tr.px, tr.py)))
    t, x, y = np.array(trace).T
    xe, ye = exact(t, x0, y0, tr.strain_factor(0.0))
    return np.max(np.abs(x - xe) / xe), np.max(np.abs(y - ye) / ye), m


@pytest.mark.parametrize("tol", [1e-3, 1e-6])
def test_cointegrated_saddle_follows_the_exact_solution(tol):
    ex, ey, m = run_saddle(tol)
    assert m.compiled                       # the transport's CasADi form, with its phase as d
    assert ex <= 3 * tol and ey <= 3 * tol, (ex / tol, ey / tol)


def test_cosimulated_saddle_at_a_50_ms_step_does_not():
    """The same run with the transport co-simulated: its exact step sees e(t) linearly
    interpolated over 50 ms (OMEGA h = 1.25 rad), a relative error of percent."""
    ex_co, ey_co, _ = run_saddle(1e-6)
    ex, ey, _ = run_saddle(1e-6, co_simulate=("transport",))
    assert ex > 1e-3 and ey > 1e-3
    assert ex > 100 * ex_co and ey > 100 * ey_co


def test_release_time_of_flight_and_handover_are_events():
    """Uniform arm (g = 1), constant flow: released at t = 0 by the input event, the time of
    flight to y = W is (L_T - W) / (U f) (f: the duct series at the release position); with
    no strain the hand-over is the forced one at y = ys + W / 4."""
    q = 0.5e-9 / 60
    tr = CellTransport("transport", width=W, entrance_profile=False, settling_velocity=0.0, x0=5e-6)
    tr.set_inputs({"q_arm_top": q, "release": 1.0})
    system = System({"transport": tr}, [])
    m = MASTERS["hybrid"](system, 0.1, tolerance=1e-6)
    m.run(2.0)
    V = tr.arm_speed(q, 5e-6, 0.0)
    assert tr.get_output("time_of_flight") == pytest.approx((tr.p.junction_distance - W) / V, rel=1e-9)
    assert tr.phase == SADDLE
    assert tr.py == pytest.approx(0.25 * W, rel=1e-9)
    assert tr.px == 5e-6


def test_outputs_of_the_continuous_form_equal_the_exact_steps():
    tr = CellTransport("transport", width=W, settling_velocity=0.0)
    tr.set_inputs({"strain_rate": 12.0, "x_stagnation": 1e-6, "y_stagnation": -2e-6, "q_arm_top": 1e-11})
    for phase, (x, y) in ((TRANSIT, (3e-6, 800e-6)), (SADDLE, (4e-6, 30e-6))):
        tr.place(x, y, phase=phase, t=0.0)
        assert np.allclose(tr.outputs(0.0, tr.x, tr.u), tr.y, rtol=1e-12, atol=0.0)
    v = tr.derivatives(0.0, tr.x, tr.u)
    k = tr.strain_factor(0.0)
    assert v[0] == pytest.approx(k * 12.0 * (4e-6 - 1e-6)) and v[1] == pytest.approx(-k * 12.0 * 32e-6)
    assert math.isclose(tr.get_output("vx"), 12.0 * 3e-6)

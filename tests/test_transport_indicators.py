"""CellTransport's state-event indicators as one CasADi expression (issue 14, eleventh session).

The hand-over indicator was a search of the switch point on 176 nodes in numpy (``_switch_point``);
it is now the nodes' linear interpolant at the cell's own position (``_sx_handover``), so the
compiled RODAS4 loop evaluates it in C.  The reference here is the search itself, as the
component's ``event_indicators`` computed it before: on the cell's paths down the arm (entrance
profile, strain rate and stagnation point moving in time, flows from slow to fast) the hybrid
master hands the cell over at the same instants with either indicator, to the root tolerance."""
import math

import numpy as np
import pytest

from components.fluidics.transport import SADDLE, TRANSIT, CellTransport
from cosim.component import ContinuousComponent
from cosim.masters import MASTERS
from cosim.system import Connection, System
from cosim.variables import output, parameter

W = 500e-6


def grid_search_indicators(self, t, x, u):
    """The indicators as ``event_indicators`` computed them before (numpy, the 176-node search)."""
    px, py, pz = x
    e, xs, ys, q, _ = u
    z = np.ones(5)
    if self.phase == TRANSIT:
        far = py - (ys + 2.0 * self.W)
        z[0] = far if far > 0.1 * self.W else py - max(
            self._switch_point(self.arm_speed(q, px, pz), e * self.strain_factor(pz), ys), float(self._grid[0]))
    if self.phase in (TRANSIT, SADDLE) and math.isnan(self.tof):
        z[1] = py - self.y_arrive
    if self.phase == SADDLE:
        z[2] = self.W - abs(px - xs)
    if self.phase == 3:
        z[3] = self.p.outlet_length - abs(px)
    if self.phase in (TRANSIT, SADDLE, 3) and self.v_settle and not self.resting:
        z[4] = self._zlim() + math.copysign(pz, self.v_settle)
    return z


class Centre(ContinuousComponent):
    """e(t) = e0 (1 + a c), ys(t) = y1 s, q constant, from the harmonic pair dc/dt = -w s,
    ds/dt = w c (c(0) = 1): the strain rate and the stagnation point move while the cell nears."""

    states = ("c", "s")
    variables = (parameter("e0", "1/s", 20.0, "mean strain rate", min=0.0, max=1e3),
                 parameter("a", "1", 0.3, "relative amplitude", min=0.0, max=1.0),
                 parameter("y1", "m", 10e-6, "stagnation point amplitude", min=0.0, max=1e-3),
                 parameter("w", "rad/s", 4.0, "angular frequency", min=0.0, max=1e3),
                 parameter("q", "m^3/s", 15e-9 / 60, "flow down the top arm", min=0.0, max=1e-6),
                 output("e", "1/s", 0.0, "strain rate"), output("ys", "m", 0.0, "stagnation point y"),
                 output("q", "m^3/s", 0.0, "flow"))

    def initial_state(self):
        return np.array([1.0, 0.0])

    def derivatives(self, t, x, u):
        return np.array([-self.p.w * x[1], self.p.w * x[0]])

    def outputs(self, t, x, u):
        return np.array([self.p.e0 * (1 + self.p.a * x[0]), self.p.y1 * x[1], self.p.q])

    def casadi_form(self):
        import casadi as ca
        t, x, u = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("u", 0)
        p = self.p
        return ca.Function("centre", [t, x, u], [ca.vertcat(-p.w * x[1], p.w * x[0]),
                                                 ca.vertcat(p.e0 * (1 + p.a * x[0]), p.y1 * x[1], p.q)])


def handover_time(e0, q, x0, method="Radau", entrance_profile=True):
    tr = CellTransport("transport", width=W, x0=x0, entrance_profile=entrance_profile)
    tr.set_inputs({"release": 1.0})
    system = System({"centre": Centre("centre", e0=e0, q=q), "transport": tr},
                    [Connection("centre.e", "transport.strain_rate"), Connection("centre.ys", "transport.y_stagnation"),
                     Connection("centre.q", "transport.q_arm_top")])
    m = MASTERS["hybrid"](system, 0.02, tolerance=1e-6, method=method)
    times = []
    fire = tr.state_event

    def record(t, x, u, which):
        if which[0] and tr.phase == TRANSIT:
            times.append((t, x[1] - u[2]))
        return fire(t, x, u, which)
    tr.state_event = record
    m.run(4.0)
    assert len(times) == 1 and tr.phase != TRANSIT
    return times[0], m


# (e0, q, x0, where the speeds meet: r = y - ys in (W/4, 2W), forced at W/4, or beyond 2 W)
CASES = [(4.0, 15e-9 / 60, 0.0, "inside"), (3.0, 15e-9 / 60, 60e-6, "inside"), (12.0, 30e-9 / 60, -100e-6, "inside"),
         (6.0, 30e-9 / 60, -100e-6, "inside"), (60.0, 30e-9 / 60, 0.0, "W/4"), (2.0, 45e-9 / 60, 0.0, "2 W")]


@pytest.mark.parametrize("e0, q, x0, where", CASES)
def test_handover_instants_equal_the_grid_search(monkeypatch, e0, q, x0, where):
    (t_new, r_new), m = handover_time(e0, q, x0)
    assert m.block.compiled.Z is not None          # the compiled block's indicators
    monkeypatch.setattr(CellTransport, "event_indicators", grid_search_indicators)
    monkeypatch.setattr(CellTransport, "casadi_indicators", lambda self: None)
    (t_old, r_old), m_old = handover_time(e0, q, x0)
    assert m_old.block.compiled.Z is None
    r = {"W/4": 0.25 * W, "2 W": 2.0 * W}.get(where)
    assert abs(r_new - r) <= 1e-11 if r else 0.26 * W < r_new < 1.99 * W
    assert abs(t_new - t_old) <= 1e-9, (t_new, t_old)
    assert abs(r_new - r_old) <= 1e-12


def test_the_forced_handover_at_a_quarter_width():
    """g = 1 and a strain rate too high for the speeds to meet within 2 W: handed over at
    y = ys + W / 4 (both indicators), where the numpy search had no zero."""
    (t, r), _ = handover_time(200.0, 15e-9 / 60, 0.0, entrance_profile=False)
    assert r == pytest.approx(0.25 * W, abs=1e-12)


@pytest.mark.slow
def test_the_compiled_loop_evaluates_the_indicators_in_c():
    """RODAS4 with the step loop in C (``loop_in_c``: no call back into Python) hands over at the
    instant Radau's run finds."""
    (t_rodas, _), m = handover_time(*CASES[0][:3], method="Rodas")
    assert m._loop_in_c and m.block.compiled.loop_in_c and m._kernel.indicators is not None
    (t_radau, _), _ = handover_time(*CASES[0][:3])
    assert abs(t_rodas - t_radau) <= 1e-6


def test_a_sinking_cell_comes_to_rest_on_the_floor():
    """The wall indicator zlim + sign(v_s) z: a cell sinking at v_s > 0 stops at z = -zlim (before,
    zlim + |z| never crossed zero and the continuous form let it sink through the floor)."""
    tr = CellTransport("transport", width=100e-6, settling_velocity=10e-6, cell_radius=5e-6)
    tr.set_inputs({"strain_rate": 0.0, "q_arm_top": 0.0})
    tr.place(0.0, 30e-6, z=-40e-6, phase=SADDLE, t=0.0)
    m = MASTERS["hybrid"](System({"transport": tr}, []), 0.1, tolerance=1e-6)
    m.run(1.0)
    assert tr.resting and tr.pz == pytest.approx(-45e-6, abs=1e-15)

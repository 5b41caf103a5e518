"""A ball bouncing on the floor: the state event of the hybrid master's tests.

h' = v, v' = -g; at h = 0 with v < 0 the velocity is reset to -e v (coefficient of
restitution e).  From rest at h0 the first impact is at t1 = sqrt(2 h0 / g), the next
ones follow at intervals 2 e^k v1 / g with v1 = g t1 (``impact_times``).
"""
from __future__ import annotations

import math

import numpy as np

from ..component import ContinuousComponent
from ..variables import output, parameter


class BouncingBall(ContinuousComponent):
    states = ("h", "v")
    variables = (
        parameter("h0", "m", 1.0, "initial height", min=0.0, max=1e4), parameter("g", "m/s^2", 9.81, "gravity", min=0.0, max=1e3),
        parameter("e", "1", 0.8, "coefficient of restitution", min=0.0, max=1.0),
        output("h", "m", 1.0, "height"), output("v", "m/s", 0.0, "velocity"),
    )

    def initial_state(self):
        self.impacts = []
        return np.array([self.p.h0, 0.0])

    def derivatives(self, t, x, u):
        return np.array([x[1], -self.p.g])

    def outputs(self, t, x, u):
        return np.array([x[0], x[1]])

    def casadi_form(self):
        """The same f and g as a CasADi Function (the compiled block, e.g. ``method: CVODES``)."""
        import casadi as ca
        t, x, u = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("u", 0)
        return ca.Function("ball_equations", [t, x, u], [ca.vertcat(x[1], -self.p.g), ca.vertcat(x[0], x[1])])

    def event_indicators(self, t, x, u):
        return np.array([x[0]])

    def casadi_indicators(self):
        import casadi as ca
        t, x, u = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("u", 0)
        return ca.Function("ball_indicators", [t, x, u], [x[0]])

    def state_event(self, t, x, u, which):
        self.impacts.append(t)
        return np.array([0.0, -self.p.e * x[1]])


def impact_times(n, h0=1.0, g=9.81, e=0.8) -> np.ndarray:
    t1 = math.sqrt(2 * h0 / g)
    v1 = g * t1
    return t1 + np.concatenate([[0.0], np.cumsum([2 * e ** k * v1 / g for k in range(1, n)])])

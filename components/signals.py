"""Signal sources for open-loop scenarios (benchmarks, stress tests).

``VoltageProfile`` outputs a piecewise-constant / piecewise-linear voltage v(t) given as a
list ``[{t: 0 s, v: 0 V}, {t: 10 ms, v: 1 mV, ramp: true}, ...]`` (``ramp: true`` ramps
linearly from the previous point, otherwise the value steps at ``t``; before the first
point v = 0, after the last one it is held).  It has no state, so it steps exactly at any
macro step and the monolithic master includes it (continuous form with zero states).
Breakpoints are announced through ``next_event_time`` so the adaptive and monolithic
masters stop on them.

Optionally a square wave is superposed: ``square_amplitude`` (V), ``square_frequency``
(Hz), starting at ``square_start`` (e.g. for kHz pump/valve step trains in stress tests).
"""
from __future__ import annotations

import math

import numpy as np

from cosim.component import ContinuousComponent, ParameterError, Status
from cosim.units import UnitError, parse_quantity
from cosim.variables import output, parameter


def parse_voltage_profile(profile) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if isinstance(profile, (int, float, str)):
        profile = [{"t": "0 s", "v": profile}]
    if not isinstance(profile, list) or not profile:
        raise ParameterError("profile", profile, "expected a list of {t, v[, ramp]}")
    ts, vs, ramps = [], [], []
    for k, item in enumerate(profile):
        if not isinstance(item, dict) or "t" not in item or "v" not in item:
            raise ParameterError("profile", item, f"entry {k}: expected {{t, v[, ramp]}}")
        try:
            ts.append(parse_quantity(item["t"], "s"))
            vs.append(parse_quantity(item["v"], "V"))
        except UnitError as exc:
            raise ParameterError("profile", item, f"entry {k}: {exc}") from None
        ramps.append(bool(item.get("ramp", False)))
    ts = np.asarray(ts, float)
    if np.any(np.diff(ts) <= 0):
        raise ParameterError("profile", profile, "times must increase strictly")
    return ts, np.asarray(vs, float), np.asarray(ramps, bool)


class VoltageProfile(ContinuousComponent):
    """Piecewise-linear voltage source (see module docstring)."""

    variables = (
        parameter("profile", "", "0 V", "list of {t, v[, ramp]}", type="string"),
        parameter("square_amplitude", "V", 0.0, "amplitude of a superposed square wave", min=0.0, max=1000.0),
        parameter("square_frequency", "Hz", 0.0, "frequency of the square wave (0 = none)", min=0.0, max=1e6),
        parameter("square_start", "s", 0.0, "start of the square wave", min=0.0, max=1e5),
        output("command", "V", 0.0, "v(t)", nominal=1e-4),
    )
    states = ()

    def setup(self):
        self.ts, self.vs, self.ramps = parse_voltage_profile(self.p.profile)
        self.x = np.zeros(0)

    def value(self, t: float) -> float:
        ts, vs = self.ts, self.vs
        if t < ts[0]:
            v = 0.0
        else:
            i = int(np.searchsorted(ts, t, side="right")) - 1
            if i >= len(ts) - 1:
                v = float(vs[-1])
            elif self.ramps[i + 1]:
                v = float(vs[i] + (vs[i + 1] - vs[i]) * (t - ts[i]) / (ts[i + 1] - ts[i]))
            else:
                v = float(vs[i])
        p = self.p
        if p.square_frequency > 0 and t >= p.square_start:
            phase = (t - p.square_start) * p.square_frequency
            v += p.square_amplitude if (phase - math.floor(phase + 1e-9)) < 0.5 else -p.square_amplitude
        return v

    def casadi_form(self):
        """v(t) as a CasADi expression (hybrid master); None with a square wave."""
        if self.p.square_frequency > 0:
            return None
        import casadi as ca
        from components.fluidics.pump_equations import piecewise_profile
        t = ca.SX.sym("t")
        v = piecewise_profile(t, self.ts, self.vs, self.ramps)
        return ca.Function(f"{self.name}_equations", [t, ca.SX.sym("x", 0), ca.SX.sym("u", 0)],
                           [ca.SX(0, 1), ca.vertcat(v)])

    def derivatives(self, t, x, u):
        return np.zeros(0)

    def outputs(self, t, x, u):
        return np.array([self.value(t)])

    def _do_step(self, t, dt):
        return Status.OK

    def next_event_time(self, t):
        events = list(self.ts[self.ts > t * (1 + 1e-12) + 1e-15][:1])
        p = self.p
        if p.square_frequency > 0:
            half = 0.5 / p.square_frequency
            k = math.floor(max(t - p.square_start, -half) / half + 1e-9) + 1
            events.append(p.square_start + max(k, 0) * half)
        later = [e for e in events if e > t * (1 + 1e-12) + 1e-15]
        return min(later) if later else None

"""Air bubbles in the device: a capillary valve in an outlet, and a compliance in the tubing.

Physics (thesis section 5.2.1, fig. 5.13; section 5.3, eq. 5.1-5.2, fig. 5.24/5.25;
DESIGN.md section 4 "Tubing and compliance")
---------------------------------------------------------------------------------------
**Capillary valve.** A bubble that fills a channel is bounded by two menisci.  Each
meniscus carries the Young-Laplace jump p_liquid - p_gas = -gamma (1/R1 + 1/R2) (radii of
curvature, positive towards the gas), so a bubble at rest in a contraction, with a front
meniscus of radius R_f (in the narrow part) and a rear one of radius R_r (wide part),
holds a pressure difference

    dp_clog = p_rear - p_front = 2 gamma (1/R_f - 1/R_r)        (spherical caps)

before it moves (eq. 5.1 is dp_b = P_r - P_l).  The thesis quotes gamma = 73.6 mN/m
(water-air, Bruus 2005), R = 50 um and 75 um and "981 Pa".  Eq. 5.2 *as printed*,
gamma (1/R_l + 1/R_r), gives 2453 Pa for those radii; 981 Pa is
2 gamma (1/50 um - 1/75 um) = 981.3 Pa, the difference of the two caps' Laplace
pressures above, so that is the formula used here (``bubble_clog_pressure``).  For a
meniscus spanning a rectangular w x h channel with contact angle theta the Laplace
pressure is gamma cos(theta) (2/w + 2/h) (Bruus 2008, ch. 7), and a bubble pushed from a
(w1, h1) channel into a (w2, h2) one needs
2 gamma cos(theta) [(1/w2 + 1/h2) - (1/w1 + 1/h1)] (``contraction_clog_pressure``).

``OutletBubble`` (a component) sits between a valve (or nothing) and the chip's gap
input of one outlet.  From ``t_enter`` it is pinned: the outlet is blocked (the chip sees
the closed gap, i.e. its leak), the pressure upstream of it rises to the centre pressure,
and the flow goes to the other outlet (fig. 5.13: "the main flow is going in the wrong
direction"), so the stagnation point jumps towards the blocked outlet by the chip's
d x_s / d imbalance at full imbalance.  When the gauge pressure upstream, ``p_gauge``
(the chip's ``p_valve_*``; the tumbler downstream is at 0 Pa gauge), exceeds the clog
pressure the bubble is pushed out (it leaves through the valve into the open tumbler;
it does not come back) and the gap passes through again.  The bubble's own compliance
V / p_abs (an isothermal gas, see below) is reported but not fed into the network: a
bubble filling a 100 um x 100 um x 1 mm outlet has V = 1e-11 m^3, C = 1e-16 m^3/Pa, a
thousandth of the syringe's 8e-14 m^3/Pa.

**Compliance.** An isothermal gas bubble of volume V0 at atmospheric pressure p_atm has
V(p) = V0 p_atm / (p_atm + p) at gauge p, so the liquid it lets in per pascal is

    C(p) = -dV/dp = V0 p_atm / (p_atm + p)^2   (~ V0 / p_atm at small gauge pressure).

``TubingBubble`` (a component) outputs C(p) for the pressure where it sits (the pump end of
the tubing: components.fluidics.tubing:PiTubing ``p_in``, or the lumped chip's ``p_pump_main``)
into that node's compliance input (PiTubing ``compliance``, or CompliantChipNetwork
``compliance_main``), which adds it to the node capacitance at the main pump end of the tubing.  C(p) is updated only when it moves by
more than ``update_tolerance`` (default 1 %) so the chip's matrix-exponential cache stays
warm; the stored-volume bookkeeping of the chip (sum C p) then holds to that tolerance on
the bubble's share (the same in the tubing).  The compliance makes the syringe pump's flow source a low-pass filter
with tau ~ R_chip C: slower response of the stagnation point to the pump, and the stored
volume makes the centre pressure lag the valves.
SI units throughout.
"""
from __future__ import annotations

import math

import numpy as np

from cosim.component import Component, ParameterError, Status
from cosim.variables import input, output, parameter

GAMMA_WATER_AIR = 73.6e-3   # N/m, thesis 5.3 (Bruus 2005)
P_ATM = 101325.0


def bubble_clog_pressure(gamma: float, r_front: float, r_rear: float) -> float:
    """2 gamma (1/R_f - 1/R_r): pressure a bubble with two spherical menisci holds (Pa)."""
    if r_front <= 0 or r_rear <= 0:
        raise ValueError("meniscus radii must be positive")
    return 2.0 * gamma * (1.0 / r_front - 1.0 / r_rear)


def eq_5_2_as_printed(gamma: float, r_left: float, r_right: float) -> float:
    """gamma (1/R_l + 1/R_r), eq. 5.2 exactly as the thesis prints it (Pa)."""
    return gamma * (1.0 / r_left + 1.0 / r_right)


def channel_meniscus_pressure(gamma: float, width: float, height: float, contact_angle: float = 0.0) -> float:
    """gamma cos(theta) (2/w + 2/h): Laplace pressure of a meniscus spanning a w x h duct (Pa)."""
    return gamma * math.cos(contact_angle) * (2.0 / width + 2.0 / height)


def contraction_clog_pressure(gamma: float, w_wide: float, h_wide: float, w_narrow: float, h_narrow: float,
                              contact_angle: float = 0.0) -> float:
    """Pressure to push a bubble from a (w_wide, h_wide) duct into a (w_narrow, h_narrow) one (Pa)."""
    return (channel_meniscus_pressure(gamma, w_narrow, h_narrow, contact_angle)
            - channel_meniscus_pressure(gamma, w_wide, h_wide, contact_angle))


def isothermal_compliance(volume: float, p_gauge: float = 0.0, p_atm: float = P_ATM) -> float:
    """-dV/dp = V0 p_atm / (p_atm + p)^2 of a bubble of volume V0 at atmospheric pressure."""
    p_abs = p_atm + p_gauge
    if volume < 0 or p_abs <= 0:
        raise ValueError("bubble volume must be >= 0 and absolute pressure > 0")
    return volume * p_atm / p_abs ** 2


class OutletBubble(Component):
    """A bubble pinned in one outlet: a capillary valve on the gap signal (module doc)."""

    variables = (
        parameter("gamma", "N/m", GAMMA_WATER_AIR, "liquid-gas surface tension (5.3, Bruus 2005)", min=0.0, max=1.0),
        parameter("r_front", "m", 50e-6, "front meniscus radius (5.3 example)", min=1e-9, max=5e-3),
        parameter("r_rear", "m", 75e-6, "rear meniscus radius (5.3 example)", min=1e-9, max=5e-3),
        parameter("clog_pressure", "Pa", float("nan"), "holding pressure (NaN = 2 gamma (1/R_f - 1/R_r))", min=0.0, max=1e7),
        parameter("volume", "m^3", 1e-11, "bubble volume (compliance output only)", min=0.0, max=1e-6),
        parameter("t_enter", "s", 0.0, "time the bubble lodges in the outlet", min=0.0, max=1e5),
        parameter("gap_open", "m", 200e-6, "gap passed on when gap_in is not connected (NaN)", min=0.0, max=1e-3),
        parameter("gap_blocked", "m", 0.0, "gap passed on while blocked (0 = the chip's leak gap)", min=0.0, max=1e-3),
        parameter("p_atm", "Pa", P_ATM, "atmospheric pressure", min=1.0, max=1e6),
        input("gap_in", "m", float("nan"), "gap from the valve (NaN = not connected: gap_open)"),
        input("p_gauge", "Pa", 0.0, "gauge pressure upstream of the bubble (chip p_valve_*)"),
        output("gap", "m", 200e-6, "gap seen by the chip", depends_on=("gap_in",)),
        output("blocked", "1", 0.0, "1 while the bubble blocks the outlet", depends_on=()),
        output("clog_pressure_out", "Pa", 0.0, "the holding pressure in use", depends_on=()),
        output("clear_time", "s", -1.0, "time the bubble was pushed out (-1 = not yet)", depends_on=()),
        output("compliance", "m^3/Pa", 0.0, "isothermal bubble compliance at the last step's pressure "
               "(not in the network)", depends_on=()),
    )

    def setup(self):
        p = self.p
        if math.isfinite(p.clog_pressure):
            self.dp_clog = p.clog_pressure
        else:
            if p.r_front >= p.r_rear:
                raise ParameterError("r_front", p.r_front, "the front (narrow) meniscus must be the smaller radius")
            self.dp_clog = bubble_clog_pressure(p.gamma, p.r_front, p.r_rear)
        self.state = "absent" if p.t_enter > 0 else "blocked"
        self.t_clear = -1.0
        self._update_outputs()

    def _do_step(self, t, dt):
        p_up = float(self.u[1])
        if self.state == "absent" and t + dt >= self.p.t_enter - 1e-12:
            self.state = "blocked"
        elif self.state == "blocked" and p_up > self.dp_clog:
            self.state, self.t_clear = "cleared", t + dt
        self.p_last = p_up
        return Status.OK

    def _update_outputs(self):
        blocked = self.state == "blocked"
        g_in = float(self.u[0])
        gap = self.p.gap_blocked if blocked else (g_in if math.isfinite(g_in) else self.p.gap_open)
        p_abs = max(self.p.p_atm + getattr(self, "p_last", 0.0), 1.0)
        self.y[:] = [gap, float(blocked), self.dp_clog, self.t_clear,
                     self.p.volume * self.p.p_atm / p_abs ** 2]


class TubingBubble(Component):
    """A gas bubble trapped in the tubing: isothermal compliance into the chip (module doc)."""

    variables = (
        parameter("volume", "m^3", 1e-9, "bubble volume at atmospheric pressure", min=0.0, max=1e-6),
        parameter("p_atm", "Pa", P_ATM, "atmospheric pressure", min=1.0, max=1e6),
        parameter("update_tolerance", "1", 0.01, "relative change of C before the output is updated", min=0.0, max=1.0),
        input("p_gauge", "Pa", 0.0, "gauge pressure where the bubble sits (tubing p_in or chip p_pump_main)"),
        output("compliance", "m^3/Pa", 0.0, "-dV/dp = V0 p_atm / (p_atm + p)^2", depends_on=()),
        output("gas_volume", "m^3", 0.0, "V0 p_atm / (p_atm + p)", depends_on=()),
    )

    def setup(self):
        self.C = isothermal_compliance(self.p.volume, 0.0, self.p.p_atm)
        self.V = self.p.volume
        self._update_outputs()

    def _do_step(self, t, dt):
        p = max(float(self.u[0]), -0.99 * self.p.p_atm)
        C = isothermal_compliance(self.p.volume, p, self.p.p_atm)
        if abs(C - self.C) > self.p.update_tolerance * self.C:
            self.C = C
        self.V = self.p.volume * self.p.p_atm / (self.p.p_atm + p)
        return Status.OK

    def _update_outputs(self):
        self.y[:] = [self.C, self.V]


def summarise_clog(results: dict, scenario=None) -> dict:
    """Summary hook of the outlet-clog scenarios: flow split, stagnation jump, clearing.

    Reads ``bubble.blocked``, ``bubble.clear_time``, ``bubble.clog_pressure_out`` and the
    chip's outlet flows, x_stagnation and valve pressures (``component.signal`` names).
    Phases: before the bubble lodges, while it blocks, after it has been pushed out.
    """
    def get(*names):
        for n in names:
            if n in results:
                return np.asarray(results[n], float)
        return None

    t = get("time", "t")
    blocked = get("bubble.blocked")
    out: dict = {}
    if t is None or blocked is None:
        return out
    ql, qr = get("chip.q_outlet_left"), get("chip.q_outlet_right")
    xs = get("chip.x_stagnation")
    pl, pc = get("chip.p_valve_left"), get("chip.p_centre")
    dp = get("bubble.clog_pressure_out")
    tc = get("bubble.clear_time")
    on = blocked > 0.5
    first_on = int(np.argmax(on)) if on.any() else None
    out["clog_pressure_Pa"] = float(dp[-1]) if dp is not None else None
    out["cleared"] = bool(tc is not None and tc[-1] >= 0)
    out["clear_time_s"] = float(tc[-1]) if out["cleared"] else None
    out["blocked_fraction"] = float(np.mean(on))

    def mean_where(v, sel):
        return float(np.mean(v[sel])) if v is not None and sel.any() else None

    before = np.zeros_like(on)
    if first_on is not None:
        before[:first_on] = True
    after = np.zeros_like(on)
    if out["cleared"]:
        after = t > out["clear_time_s"] + 0.2 * (t[-1] - out["clear_time_s"])
    # last part of the blocked phase (settled)
    during = on.copy()
    if on.any():
        idx = np.flatnonzero(on)
        during[:] = False
        during[idx[len(idx) // 2:]] = True
    for name, sel in (("before", before), ("blocked", during), ("after", after)):
        if ql is not None and qr is not None and sel.any():
            tot = ql[sel] + qr[sel]
            share = ql[sel] / np.where(np.abs(tot) > 0, tot, np.nan)
            out[f"q_left_share_{name}"] = float(np.nanmean(share)) if np.isfinite(share).any() else None
        out[f"x_stagnation_{name}_um"] = None if mean_where(xs, sel) is None else mean_where(xs, sel) * 1e6
    if out.get("x_stagnation_blocked_um") is not None and out.get("x_stagnation_before_um") is not None:
        out["x_stagnation_jump_um"] = out["x_stagnation_blocked_um"] - out["x_stagnation_before_um"]
    if pl is not None and on.any():
        out["p_blocked_outlet_max_Pa"] = float(np.max(pl[on]))
    if pc is not None:
        out["p_centre_max_Pa"] = float(np.max(pc))
    return out

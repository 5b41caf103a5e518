"""Commissioning: the valve bias and the plant gain of the assembled device, at setup.

What the bench would do by hand, done on the models the scenario assembles (its chip and
valves, with their parameters as resolved):

* Operating point: the first hold level's main flow (times ``level_scale``), no cell flow
  (the supervisor's hold phase), the chip network at steady state (its exact exponential
  step over 100 s settles every RC mode) and each valve at its static force balance
  K_f V/R = k x + A_p p_chamber (the valve's ``quasi_static`` fidelity, ideal DAC: the
  commissioned gain is the slope the quantised DAC follows on average).  Chip and valves
  are coupled both ways (the chip's valve pressure loads the membrane, the gap sets the
  chip's resistance): the gaps solve g = gaps(command, p_valve(g)) by Powell's hybrid
  method, started from the common gap that brackets g - gaps(p_valve(g, g)) (monotone:
  pressure opens the valve), falling back to alternating monotone 1D balances; plain
  fixed-point iteration oscillates where dp/dg is large (near closing, or the bench's soft
  membrane: ~2 um of gap per Pa).
* Bias (two membrane valves, thesis 4.3): the common command at which the mean gap equals
  the design operating gap ``parameters.valve_gap``; by the mirror symmetry of the cross
  slot the stagnation point of identical valves is then centred (x_s = 0).  A coil
  mismatch the scenario introduces (``resistance_factor``) is part of the assembled device,
  so it is in the model here; the residual x_s at the bias is recorded in ``derived``.
* Bias (one-actuator dual valve, fig. 5.27): the differential command at which x_s = 0.
* Plant gain G = d x_s / d delta about the bias, delta the controller's differential
  command (command_left = bias + delta/2, command_right = bias - delta/2; dual valve:
  command = dual_bias + delta), by a central difference over +-1 mV (x_s is smooth in
  delta; the O(h^2) error is < 1e-6 relative at this step).

* Gain schedule (two membrane valves; ``plant_gain_schedule: auto``): with the valve pushing
  fluid (issue 15) x_s follows the swept flow A_p dx/dt relative to the main flow, so G falls
  with the flow (-187 um/V at 0.5 uL/min, -86 um/V at 1.3 uL/min on the sized coil): one G
  at the first level is up to 2x wrong at the top level and at the low capture flow.  The
  loop's G at each flow of a log grid over [0.1 x lowest, 1.5 x highest level] (the bias
  held) is the real part of the linearised two-way plant's response at 10 Hz
  (:func:`components.valve.plant_response.linearise`; flat within 1 % from 1 to 100 Hz:
  the slower chamber modes, 0.2-25 s, are the filter's drifting offset b), tabulated
  against the model's strain rate there; the controller interpolates it in e.
  Operating point of each row: the gaps of a hold, not the static balance at that flow
  (:func:`components.valve.plant_response.held_gap_point`).  The membrane's slow mode (tip
  motion against its swept flow through the chamber; tau = 24 / 18 / 13 s at 0.5 / 0.79 /
  1.33 uL/min on the sized coil, the plant's slowest eigenvalue) keeps the gaps near the
  first level's balance, where the device was commissioned, while the chip's RC modes
  (0.16, 0.8 s) and the coil (< 1 ms) settle: a row's gaps are the first level's relaxed
  for ``RELAX_TIME`` = 5 s towards that flow's balance, g = g_bal + (g_1 - g_bal)
  exp(-5 s / tau) (the seconds a run spends above its first level: the envelope's 5 s test
  hold, the main job's 6 s from its first to its top level).  G there is 0.94 / 0.89 x the
  static-balance value at 0.79 / 1.33 uL/min (the running device's 0.85-0.92 x identified
  in closed loop, scenarios/results/envelope.md).  Checked against +-5 mV command steps on
  the running device 5 s after the flow stepped from the first level to 1.19 uL/min (the
  valves started in the first level's balance): within 0.5 %, 1.6 / 2.5 % at 2.5 / 8 s; the
  static balance is 11 % off (tests/test_commissioning.py).
* G against the gap: a row also states its gap h_row and n = d ln G / d ln h there (the secant
  to 0.85 h_row, at the row's flow), so a controller that tracks the gaps (the valve-chip e
  model, components.control.strain_rate_estimate) uses G(e, h) = G_row (h / h_row)^n
  (:func:`components.control.design_plant.gain_schedule`).  On a short climb the gaps are not
  where the 5 s hold puts them: the 1000 fps envelope run at 386 1/s holds its test level at
  29.7 um against the row's 37.5 um, where G is 0.83 x the row's (n ~ 1: G ~ h), which took
  the 0.7 gain case below the LQG's lower gain margin (0.61 at 325 1/s, a 28 Hz mode;
  scenarios/results/envelope.md, session 10).
* Valve lag (``tau_valve: auto``): the first-order lag with the plant's phase at 300 Hz,
  tau = tan(phase lag) / omega (0.11 ms for the sized coil: the valve's two-way corner).

The controller's ``bias_command``/``dual_bias``, ``plant_gain``, ``plant_gain_schedule`` and
``tau_valve`` are computed when the scenario gives ``auto``; a value the scenario states is kept.  A valve whose
``initial_command``/``initial_p_gauge`` is ``auto`` starts at the bias in static balance with
its chamber pressure there (a two-way valve settles in A_p^2 R_chamber / k ~ 40 s).  The PID gains of the
controller are normalised by G (delta = (1/G)[kp x + ...]) and the LQR gain is re-solved
from G at setup, so a commissioned G commissions the loop gains too.
"""
from __future__ import annotations

import copy
import json
import math

import numpy as np
from scipy.optimize import brentq, root

from cosim.component import ParameterError
from cosim.errors import ScenarioError
from cosim.scenario import given_parameters, si_parameters
from cosim.units import UnitError, parse_quantity

AUTO = "auto"
DELTA_STEP = 1e-3      # V, half-width of the central difference
RELAX_TIME = 5.0       # s, the gaps' drift from the first level's balance in a schedule row
GAP_SECANT = 0.85      # a row's G(gap) exponent: the secant from its hold gap to this fraction of it


VALVE_START = ("initial_command", "initial_p_gauge")   # a valve's 'auto' start: bias and its chamber pressure
DEVICE_PARTS = ("chip", "valve", "valve_left", "valve_right", "controller")   # what commissioning reads
_COMMISSIONED: dict[str, dict] = {}     # one device, many cells: a study commissions it once per process


def _build(raw: dict, name: str, **extra):
    cspec = raw["components"][name]
    given = {k: v for k, v in (cspec.get("parameters") or {}).items() if not (k in VALVE_START and v == AUTO)}
    cls, params = given_parameters({"components": {name: {**cspec, "parameters": given}}}, name)
    try:
        return cls(name, **{**params, **extra})
    except ParameterError as exc:
        raise ScenarioError(f"components.{name}.parameters.{exc.key}", exc.value, exc.message) from None


class StaticDevice:
    """The chip network and its valves at steady state for held commands (module docstring)."""

    def __init__(self, raw: dict, q_main: float, q_cell: float = 0.0):
        from components.device import lumped
        raw = lumped(raw)         # separate tubings folded back into the one chip network
        comps = raw["components"]
        self.dual = "valve" in comps and comps["valve"].get("type", "").endswith(":DualValve")
        names = ["valve"] if self.dual else ["valve_left", "valve_right"]
        self.valves = [_build(raw, n, fidelity="quasi_static", ideal_dac=True, dac_update_rate=0.0)
                       for n in names]
        self.chip = _build(raw, "chip")
        self.q_main, self.q_cell, self.t = q_main, q_cell, 0.0
        # the chip outputs the valves' pressure inputs are wired to, as the scenario wires them
        source = {t: s for s, t in raw.get("connections") or []}
        inputs = ["valve.p_gauge_left", "valve.p_gauge_right"] if self.dual else [f"{n}.p_gauge" for n in names]
        self.pressure_outputs = []
        for target in inputs:
            ref = source.get(target, "")
            if not ref.startswith("chip."):
                raise ScenarioError("connections", None, f"commissioning needs {target} driven by the chip")
            self.pressure_outputs.append(ref.split(".", 1)[1])

    def _gaps(self, commands, p_left, p_right):
        if self.dual:
            v = self.valves[0]
            v.set_inputs(dict(command=commands[0], p_gauge_left=p_left, p_gauge_right=p_right))
            v.do_step(v.t, 1e-3)
            out = v.get_outputs()
            return out["gap_left"], out["gap_right"]
        gaps = []
        for v, c, p in zip(self.valves, commands, (p_left, p_right)):
            v.set_inputs(dict(command=c, p_gauge=p))
            v.do_step(v.t, 1e-3)
            gaps.append(v.get_outputs()["gap"])
        return tuple(gaps)

    def _pressures(self, chip_out: dict) -> tuple[float, float]:
        return chip_out[self.pressure_outputs[0]], chip_out[self.pressure_outputs[1]]

    def _chip(self, gaps) -> dict:
        self.chip.set_inputs(dict(q_main=self.q_main, q_cell=self.q_cell, gap_left=gaps[0], gap_right=gaps[1]))
        self.chip.do_step(self.t, 100.0)
        self.t += 100.0
        return self.chip.get_outputs()

    def solve(self, commands) -> dict:
        """Steady chip outputs (plus the gaps) for held valve ``commands``: the gaps g solve
        g = gaps(commands, p_valve(g)) (Powell's hybrid method, in um)."""
        def residual(g_um):
            out = self._chip(1e-6 * g_um)
            return g_um - 1e6 * np.array(self._gaps(commands, *self._pressures(out)))
        def residual_common(g):          # both gaps equal to g: monotone (pressure opens)
            out = self._chip((g, g))
            return g - float(np.mean(self._gaps(commands, *self._pressures(out))))
        start = 1e6 * brentq(residual_common, 1e-9, 1e-2, xtol=1e-15)
        sol = root(residual, [start, start], method="hybr", options={"xtol": 1e-13})
        g = 1e-6 * sol.x if sol.success else self._alternating(commands, 1e-6 * start)
        out = self._chip(g)
        return {**out, "gap_left": g[0], "gap_right": g[1]}

    def _alternating(self, commands, g0: float) -> np.ndarray:
        """Fallback: each gap in turn from its own monotone 1D balance, the other held."""
        g = np.array([g0, g0])
        for _ in range(100):
            old = g.copy()
            for k in (0, 1):
                def r(x, k=k):
                    trial = g.copy()
                    trial[k] = x
                    out = self._chip(trial)
                    return x - self._gaps(commands, *self._pressures(out))[k]
                g[k] = brentq(r, 1e-9, 1e-2, xtol=1e-15)
            if np.all(np.abs(g - old) <= 1e-10 * np.abs(g)):
                return g
        raise ScenarioError("components.chip", None, "commissioning: no steady chip-valve state")


def operating_flow(ctrl: dict) -> float:
    """The first hold level's main flow times ``level_scale`` [m^3/s]."""
    from components.control.supervisor import parse_levels

    return parse_levels(ctrl["levels"])[0][0] * ctrl["level_scale"]


def commission_two_valves(dev: StaticDevice, gap: float, c_lo: float, c_hi: float) -> dict:
    """Bias command for a mean gap ``gap``, and G = d x_s / d delta about it."""
    def mean_gap(c):
        o = dev.solve((c, c))
        return 0.5 * (o["gap_left"] + o["gap_right"]) - gap
    # bracket upward from the command that gives the gap without pressure (the pressure on
    # the tip opens the valves, so the bias lies above it); never into a closed valve
    g0 = lambda c: 0.5 * sum(dev._gaps((c, c), 0.0, 0.0)) - gap
    if g0(c_lo) * g0(c_hi) > 0:
        raise ScenarioError("parameters.valve_gap", f"{gap * 1e6:.4g} um", "not reachable within the controller's "
                            f"command range [{c_lo:g}, {c_hi:g}] V")
    lo = brentq(g0, c_lo, c_hi, xtol=1e-12)
    hi, step = lo, 0.01 * (c_hi - c_lo)
    while mean_gap(hi) > 0:
        lo, hi = hi, min(hi + step, c_hi)
        if lo == c_hi:
            raise ScenarioError("parameters.valve_gap", f"{gap * 1e6:.4g} um", "not reachable with the pressure "
                                f"of the operating point within [{c_lo:g}, {c_hi:g}] V")
    c_lo, c_hi = lo, hi
    bias = brentq(mean_gap, c_lo, c_hi, xtol=1e-12, rtol=1e-12)
    h = DELTA_STEP
    xs_p = dev.solve((bias + h / 2, bias - h / 2))["x_stagnation"]
    xs_m = dev.solve((bias - h / 2, bias + h / 2))["x_stagnation"]
    at = dev.solve((bias, bias))
    return dict(bias_command=bias, plant_gain=(xs_p - xs_m) / (2 * h), x_stagnation_at_bias=at["x_stagnation"],
                gap_left=at["gap_left"], gap_right=at["gap_right"], strain_rate=at["strain_rate"],
                p_chamber_left=at["p_chamber_left"], p_chamber_right=at["p_chamber_right"])


def commission_dual_valve(dev: StaticDevice, c_lo: float, c_hi: float) -> dict:
    """Differential command that centres x_s, and G = d x_s / d command about it."""
    def xs(c):
        return dev.solve((c,))["x_stagnation"]
    if xs(c_lo) * xs(c_hi) > 0:
        raise ScenarioError("components.controller.parameters.command_max_dual", None,
                            "no command in range centres the stagnation point")
    bias = brentq(xs, c_lo, c_hi, xtol=1e-12, rtol=1e-12)
    h = DELTA_STEP
    at = dev.solve((bias,))
    return dict(dual_bias=bias, plant_gain=(xs(bias + h) - xs(bias - h)) / (2 * h),
                gap_left=at["gap_left"], gap_right=at["gap_right"], strain_rate=at["strain_rate"])


def loop_plant(raw: dict, ctrl: dict, bias: float, n: int = 8, f_gain: float = 10.0,
               f_lag: float = 300.0) -> dict:
    """G against e over the levels' flows and the valve lag, from the linearised two-way
    plant at the bias with the gaps of a hold (module docstring)."""
    from components.control.supervisor import parse_levels
    from components.valve.plant_response import linearise

    from components.device import lumped
    _, chip = given_parameters(lumped(raw), "chip")
    vspec = raw["components"]["valve_left"]
    written = {k: v for k, v in (vspec.get("parameters") or {}).items() if k not in VALVE_START}
    _, valve = given_parameters({"components": {"valve_left": {**vspec, "parameters": written}}}, "valve_left")
    qs = [q * ctrl["level_scale"] for q, _ in parse_levels(ctrl["levels"])]
    g_first = linearise(chip, valve, q_main=qs[0], bias=bias).operating["gap_left"]
    rows, tau = [], None
    for q in np.geomspace(0.1 * min(qs), 1.5 * max(qs), n):
        gap = linearise(chip, valve, q_main=float(q), bias=bias).gap_after(g_first, RELAX_TIME)
        P = linearise(chip, valve, q_main=float(q), bias=bias, held_gap=gap)
        h_gain, h_lag = P.frequency_response([f_gain, f_lag], per_command=True)[:, 0]
        h_low = linearise(chip, valve, q_main=float(q), bias=bias, held_gap=GAP_SECANT * gap).frequency_response(
            [f_gain], per_command=True)[0, 0]
        rows.append({"q_main": float(f"{q:.6g}"), "strain_rate": round(float(P.operating["strain_rate"]), 5),
                     "plant_gain": float(f"{h_gain.real:.6g}"), "gap": float(f"{gap:.6g}"),
                     "gap_exponent": round(math.log(h_gain.real / h_low.real) / -math.log(GAP_SECANT), 4)})
        if tau is None:
            lag = abs(math.atan2(h_lag.imag, h_lag.real) - math.atan2(h_gain.imag, h_gain.real))
            lag = min(lag, 2 * math.pi - lag)
            tau = math.tan(lag) / (2 * math.pi * f_lag)
    return {"plant_gain_schedule": rows, "tau_valve": tau}


def si_value(value, unit: str, where: str) -> float:
    """``value`` parsed to SI ``unit``; a unit error names ``where``."""
    try:
        return parse_quantity(value, unit)
    except UnitError as exc:
        raise ScenarioError(where, value, str(exc)) from None


def controller_parameters(raw: dict) -> dict:
    """The controller's SI parameters with the defaults standing in for its ``auto`` entries
    (what commissioning is computed from, before it fills them)."""
    cspec = raw["components"]["controller"]
    given = {k: v for k, v in (cspec.get("parameters") or {}).items() if v != AUTO}
    return si_parameters({"components": {"controller": {**cspec, "parameters": given}}}, "controller")[1]


def commission(raw: dict) -> dict:
    """Setup hook: fill the controller's ``auto`` bias and plant gain from the device models."""
    comps = raw.get("components") or {}
    ctrl_raw = (comps.get("controller") or {}).get("parameters") or {}
    keys = [k for k in ("bias_command", "dual_bias", "plant_gain", "plant_gain_schedule", "tau_valve")
            if ctrl_raw.get(k) == AUTO]
    starts = [n for n in ("valve_left", "valve_right")
              if any(((comps.get(n) or {}).get("parameters") or {}).get(k) == AUTO for k in VALVE_START)]
    if not keys and not starts:
        return raw
    if "controller" not in comps:           # open loop: no operating level to commission at
        for n in starts:                    # the valves start at x = 0 (their default)
            for k in VALVE_START:
                if comps[n]["parameters"].get(k) == AUTO:
                    del comps[n]["parameters"][k]
        return raw
    where = "components.controller.parameters"
    key = json.dumps([{n: comps[n] for n in DEVICE_PARTS if n in comps}, raw.get("connections"),
                      (raw.get("parameters") or {}).get("valve_gap"), keys], sort_keys=True, default=str)
    if key not in _COMMISSIONED:
        _COMMISSIONED[key] = device_operating_point(raw, keys)
    res = copy.deepcopy(_COMMISSIONED[key])
    for n, side in ((n, n.split("_")[1]) for n in starts):       # start each valve at its commissioned state
        vp = comps[n]["parameters"]
        if "bias_command" not in res:
            raise ScenarioError(f"components.{n}.parameters.initial_command", AUTO, "not commissioned for this valve")
        if vp.get("initial_command") == AUTO:
            vp["initial_command"] = f"{res['bias_command']:.9g} V"
        if vp.get("initial_p_gauge") == AUTO:
            vp["initial_p_gauge"] = f"{res[f'p_chamber_{side}']:.9g} Pa"
    units = dict(bias_command="V", dual_bias="V", plant_gain="m/V", tau_valve="s")
    for k in [k for k in keys if k == "plant_gain_schedule"]:
        if k not in res:
            raise ScenarioError(f"{where}.{k}", AUTO, "not commissioned for this valve arrangement")
        ctrl_raw[k] = res.pop(k)
        keys.remove(k)
    for k in keys:
        if k not in res:
            raise ScenarioError(f"{where}.{k}", AUTO, "not commissioned for this valve arrangement")
        ctrl_raw[k] = f"{res[k]:.9g} {units[k]}"
    raw.setdefault("derived", {})["commissioning"] = {
        "q_main": f"{res.pop('q_main'):.6g} m^3/s", **{k: f"{v:.9g}" for k, v in res.items()}}
    return raw


def device_operating_point(raw: dict, keys: list[str]) -> dict:
    """The commissioned bias, gaps, chamber pressures and plant gain (and the G(e) schedule and
    valve lag if asked for) of the device in ``raw``, with its operating flow ``q_main``."""
    ctrl = controller_parameters(raw)
    dev = StaticDevice(raw, operating_flow(ctrl))
    if dev.dual:
        res = commission_dual_valve(dev, -ctrl["command_max_dual"], ctrl["command_max_dual"])
    else:
        gap = si_value((raw.get("parameters") or {}).get("valve_gap"), "m", "parameters.valve_gap")
        res = commission_two_valves(dev, gap, ctrl["command_min"], ctrl["command_max"])
    if not dev.dual and {"plant_gain_schedule", "tau_valve"} & set(keys):
        res.update(loop_plant(raw, ctrl, res["bias_command"]))
    res["q_main"] = dev.q_main
    return res

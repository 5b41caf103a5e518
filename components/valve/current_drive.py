"""The voice-coil valve in current drive with a preloaded spring: no coil force at the operating gap.

Physics (issue 15, item 4c; DESIGN 4; components.valve.valves, components.valve.voice_coil)
---------------------------------------------------------------------------------------
The sized valve of the standard device (``components.device:SIZED_VALVE``) holds its
operating gap h_op with a coil force: at the bias, K_f i_0 = k x_op + A_p p_op with
x_op = h0 - h_op (k the membrane stiffness, p_op the chamber pressure at the operating
point), so it dissipates R i_0^2 all the time, and in voltage drive that force drifts with
R(T) (copper, +0.39 %/K) and with the +-12.5 % resistance tolerance.  Here

* the amplifier is a transconductance stage (``drive_mode: current``): i = G_i u through a
  5 kHz PI current loop, so the force K_f G_i u does not depend on R;
* a guide spring is pre-tensioned so that its constant force does the holding,
  F_0 = k x_op + A_p p_op (``spring_preload``, set by :func:`preload_for_zero_coil_force`
  at setup from the assembled chip and valves at the first hold level, no cell flow),
  so i = 0 at the operating gap: no bias heating, and the DAC's range is spent on the
  differential command only (the bias command comes out ~0 V).
* G_i = 8.53 mA/V: the sized voltage drive's force per DAC step (0.0341 V/V over 4 ohm),
  so the comparison with the voltage-driven valve isolates the drive and the spring.

A constant-force preload does not change the plant's dynamics (k is unchanged); what it
changes is the heating and the force's dependence on R.  ``CURRENT_DRIVE_STRETCHER`` is the
standard assembly with these valves (its hooks: consistency, the preload, commissioning).
"""
from __future__ import annotations

import copy

from cosim.errors import ScenarioError
from cosim.scenario import given_parameters

AUTO = "auto"
VALVES = ("valve_left", "valve_right")
TRANSCONDUCTANCE = 0.0341 / 4.0     # A/V: the sized voltage drive's 0.0341 V/V over its 4 ohm coil


def _operating_point(raw: dict) -> tuple[float, dict]:
    """The design gap and the chip's steady outputs with both valves at it (first hold level)."""
    from components.control.commissioning import controller_parameters, operating_flow, si_value

    ctrl = controller_parameters(raw)
    gap = si_value((raw.get("parameters") or {}).get("valve_gap"), "m", "parameters.valve_gap")
    cls, params = given_parameters(raw, "chip")
    chip = cls("chip", **params)
    chip.set_inputs(dict(q_main=operating_flow(ctrl), q_cell=0.0, gap_left=gap, gap_right=gap))
    chip.do_step(0.0, 100.0)                 # exact step: every RC mode settled
    return gap, chip.get_outputs()


def preload_for_zero_coil_force(raw: dict) -> dict:
    """Setup hook: each valve's ``spring_preload: auto`` becomes F_0 = k (h0 - h_op) + A_p p_op."""
    comps = raw.get("components") or {}
    names = [n for n in VALVES if ((comps.get(n) or {}).get("parameters") or {}).get("spring_preload") == AUTO]
    if not names:
        return raw
    if "controller" not in comps:
        raise ScenarioError(f"components.{names[0]}.parameters.spring_preload", AUTO,
                            "needs a controller (its first hold level is the operating point)")
    gap, out = _operating_point(raw)
    for n in names:
        trial = copy.deepcopy(raw)
        vp = trial["components"][n]["parameters"]
        vp["spring_preload"] = "0 N"
        for k in ("initial_command", "initial_p_gauge"):
            vp.pop(k, None)
        cls, params = given_parameters(trial, n)
        valve = cls(n, **params)
        x_op = valve.p.gap_open - gap
        p_op = out[f"p_chamber_{n.split('_')[1]}"]
        F0 = valve.core.prm.k * x_op + valve.area * p_op
        comps[n]["parameters"]["spring_preload"] = f"{F0:.9g} N"
        raw.setdefault("derived", {}).setdefault("spring_preload", {})[n] = {
            "F0_N": f"{F0:.9g}", "k_N_per_m": f"{valve.core.prm.k:.6g}", "x_op_m": f"{x_op:.6g}",
            "p_chamber_op_Pa": f"{p_op:.6g}"}
    return raw


def _current_drive_assembly() -> dict:
    from components.device import LUMPED_STRETCHER

    asm = copy.deepcopy(LUMPED_STRETCHER)
    for n in VALVES:
        asm["components"][n]["parameters"].update(
            {"drive_mode": "current", "amplifier_gain": TRANSCONDUCTANCE, "spring_preload": AUTO})
    ctrl = asm["components"]["controller"]["parameters"]
    ctrl.update({"command_min": "-0.95 V", "command_max": "0.95 V"})
    asm["setup"] = ["components.device:check_consistency", "components.valve.current_drive:preload_for_zero_coil_force",
                    "components.control.commissioning:commission"]
    return asm


CURRENT_DRIVE_STRETCHER = _current_drive_assembly()

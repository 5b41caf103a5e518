"""The standard stretcher with pressure-regulated outlets instead of actuated valves (issue 15, 4a).

``REGULATED_STRETCHER`` is components.device:STRETCHER with each membrane valve replaced by a
components.valve.pressure_regulator:PressureRegulator (``regulator_left``/``_right``): the
valve fixed at the design gap ``valve_gap``, its outlet hole into a reservoir at the regulated
pressure; the controller's commands are the regulators' set-point voltages.  Its setup hook
:func:`commission_regulators` plays the part of components.control.commissioning for it:

* geometry: the regulators' land, hole, leak gap and viscosity must be the chip's (their
  Norton-equivalent flow p_r / R_2 is exact only for the chip's own R_2), and the restriction
  gap is ``parameters.valve_gap``;
* bias: the controller's ``bias_command`` (0.2 V: p_b = 50 Pa, room for the differential
  command on both sides of a regulator that cannot go below 0 Pa gauge); both reservoirs at
  p_b give x_s = 0 by the mirror symmetry, and p_b only shifts every node pressure;
* plant gain G = d x_s / d delta about the bias (command_left = bias + delta/2,
  command_right = bias - delta/2), from the chip's steady state at the first hold level's
  flow by a central difference over +-1 mV (exact here: x_s is linear in the imbalance
  while it is < 1);
* each regulator starts at p_b (``initial_pressure: auto``).
"""
from __future__ import annotations

import copy
import math

from cosim.errors import ScenarioError
from cosim.scenario import given_parameters, si_parameters

AUTO = "auto"
SIDES = ("left", "right")
DELTA_STEP = 1e-3            # V
# regulator parameter -> the chip parameter it must equal
SAME_AS_CHIP = {"land_length": "valve_land_length", "land_width": "valve_land_width",
                "outlet_hole_diameter": "valve_outlet_hole_diameter", "hole_length": "valve_hole_length",
                "leak_gap": "leak_gap", "viscosity": "viscosity", "restriction_gap": None}


def commission_regulators(raw: dict) -> dict:
    """Setup hook (module docstring): check the geometry, fill bias, plant gain, start pressure."""
    from components.control.commissioning import controller_parameters, operating_flow, si_value

    comps = raw["components"]
    gap = si_value((raw.get("parameters") or {}).get("valve_gap"), "m", "parameters.valve_gap")
    _, chip_p = si_parameters(raw, "chip")
    regs = {}
    for side in SIDES:
        name = f"regulator_{side}"
        trial = copy.deepcopy(raw)
        rp = trial["components"][name].setdefault("parameters", {})
        if rp.get("initial_pressure") == AUTO:
            del rp["initial_pressure"]
        cls, params = given_parameters(trial, name)
        _, full = si_parameters(trial, name)
        for key, chip_key in SAME_AS_CHIP.items():
            want = gap if chip_key is None else chip_p[chip_key]
            if not math.isclose(full[key], want, rel_tol=1e-9):
                where = "parameters.valve_gap" if chip_key is None else f"components.chip.parameters.{chip_key}"
                raise ScenarioError(f"components.{name}.parameters.{key}", full[key], f"must equal {where} = {want:.6g}")
        regs[side] = cls(name, **params)
    ctrl = controller_parameters(raw)
    q_main = operating_flow(ctrl)
    cp = comps["controller"]["parameters"]
    bias = si_value(cp.get("bias_command"), "V", "components.controller.parameters.bias_command")
    cls, params = given_parameters(raw, "chip")
    chip = cls("chip", **params)

    def x_s(c_left, c_right):
        q = [regs[s].gain * c / regs[s].R2 for s, c in zip(SIDES, (c_left, c_right))]
        chip.set_inputs(dict(q_main=q_main, q_cell=0.0, gap_left=gap, gap_right=gap,
                             q_displaced_left=q[0], q_displaced_right=q[1]))
        chip.x[:] = 0.0
        chip.do_step(0.0, 100.0)                  # exact step: every RC mode settled
        return chip.get_outputs()

    at = x_s(bias, bias)
    G = (x_s(bias + DELTA_STEP / 2, bias - DELTA_STEP / 2)["x_stagnation"]
         - x_s(bias - DELTA_STEP / 2, bias + DELTA_STEP / 2)["x_stagnation"]) / (2 * DELTA_STEP)
    if cp.get("plant_gain") == AUTO:
        cp["plant_gain"] = f"{G:.9g} m/V"
    for side in SIDES:
        rp = comps[f"regulator_{side}"].setdefault("parameters", {})
        if rp.get("initial_pressure") == AUTO:
            rp["initial_pressure"] = f"{regs[side].gain * bias:.9g} Pa"
    raw.setdefault("derived", {})["commissioning"] = {
        "q_main": f"{q_main:.6g} m^3/s", "bias_command": f"{bias:.9g}", "plant_gain": f"{G:.9g}",
        "bias_pressure_Pa": f"{regs['left'].gain * bias:.6g}", "R_to_reservoir": f"{regs['left'].R2:.6g}",
        "x_stagnation_at_bias": f"{at['x_stagnation']:.6g}", "strain_rate": f"{at['strain_rate']:.6g}",
        "p_chamber_left": f"{at['p_chamber_left']:.6g}", "um_per_lsb": f"{1e6 * G * regs['left'].p.resolution / regs['left'].gain:.6g}"}
    return raw


def _regulated_assembly() -> dict:
    from components.device import LUMPED_STRETCHER

    asm = copy.deepcopy(LUMPED_STRETCHER)
    for side in SIDES:
        del asm["components"][f"valve_{side}"]
        asm["components"][f"regulator_{side}"] = {
            "type": "components.valve.pressure_regulator:PressureRegulator",
            "parameters": {"restriction_gap": "${valve_gap}", "viscosity": "${viscosity}",
                           "initial_pressure": AUTO, "seed": 11 if side == "left" else 12}}
    conns = [c for c in asm["connections"] if not any(ref.startswith("valve_") for ref in c)]
    for side in SIDES:
        conns += [[f"controller.command_{side}", f"regulator_{side}.command"],
                  [f"regulator_{side}.gap", f"chip.gap_{side}"],
                  [f"regulator_{side}.q_displaced", f"chip.q_displaced_{side}"]]
    asm["connections"] = conns
    asm["components"]["controller"]["parameters"].update(
        {"bias_command": "0.2 V", "plant_gain": AUTO, "tau_valve": "10 ms"})
    asm["components"]["controller"]["parameters"].pop("plant_gain_schedule", None)   # G(e): voice-coil valve only
    asm["setup"] = ["components.device:check_consistency", "components.valve.regulator_device:commission_regulators"]
    return asm


REGULATED_STRETCHER = _regulated_assembly()

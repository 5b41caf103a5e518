"""The standard cross-slot cell stretcher as an assembly (``assembly: components.device:STRETCHER``).

What it holds (thesis chapters 4-5; DESIGN.md section 4): the main and cell syringe pumps in
follow mode (250 uL glass syringes, stepper micro-steps with their rise, 4.5), 100 mm of silicone tubing
per pump (components.fluidics.tubing:PiTubing, 4.5, appendix G), the chip network fed by the tubings' pressures
(components.fluidics.chip:PressureFedChip, 4.2), two PDMS membrane valves driven by the voice coil + drive
that ``cosim size-actuator`` sizes for a valve that pushes fluid (components/valve/sizing.py:
K_f 0.2946 N/A, 4 ohm, 0.4 mH, 3.5 g, amplifier 0.0341 V/V, no guide spring), the cell transport from the
T-junction, the reduced 3T3 fibroblast, the bench's 60 fps camera, and the
tracker-controller with its supervisor (fill, inject 0.6 uL/min, capture, hold, ramp).

Physical values are bound once in ``parameters`` (``width``, ``viscosity``, ``cell_radius``,
``tube_length``, ``junction_distance``, ``valve_gap``) and referenced as ``${name}`` by
every component that uses them.  The controller's ``bias_command`` and ``plant_gain`` are ``auto``: the
commissioning hook (components.control.commissioning) computes them from the assembled
chip and valves at setup.  ``check_consistency`` refuses a scenario in which two
components describe the same physical thing differently.

What flows both ways at each interface (the connections below): pumps -> tubing flow (the
tubing's pressure does not load the pumps: follow-mode flow sources); tubing -> chip the
pressure at the chip's inlet hole (a state of the tubing) and chip -> tubing the flow the chip
draws (pressure/volume: the volume the tubing delivers is the chip's ``volume_pumped``); the
two tubings and the chip are together exactly the lumped network of ``LUMPED_STRETCHER``
(ChipNetwork with ``include_tubing``: same nodes, resistances and compliances, so the same
ODE; scenarios/results/tubing_split.md); chip -> valve chamber
pressure (and its driving-point resistance) and valve -> chip gap and swept flow A_p dx/dt
(force/displacement and pressure/volume through the membrane, issue 15); chip -> transport
the local saddle flow (the cell does not perturb the flow, cell radius << width);
transport + cell -> camera the cell's pose and shape; camera -> controller measurements;
controller -> valves commands and -> pumps flow set points.
"""
from __future__ import annotations

import copy
import math

from cosim.errors import ScenarioError
from cosim.scenario import si_parameters

# the two-way sizing of `cosim size-actuator` (issue 15): a 1 g coil (+ 2.5 g payload), no guide
# spring, the amplifier attenuated to 0.0341 V/V (39 mPa of chamber pressure per DAC step);
# the valve starts at the commissioned bias (it settles with A_p^2 R_chamber / k ~ 40 s)
SIZED_VALVE = {"actuator": "A12-17-000A", "force_constant": "0.2946 N/A", "resistance": "4 ohm",
               "inductance": "0.4 mH", "moving_mass": "3.5 g", "amplifier_gain": 0.0341,
               "viscosity": "${viscosity}", "initial_command": "auto", "initial_p_gauge": "auto"}

CHIP = {"width": "${width}", "viscosity": "${viscosity}", "junction_distance": "${junction_distance}",
        "tube_length_main": "${tube_length}", "tube_length_cell": "${tube_length}",
        # glass barrel, PTFE-tipped plunger: its compliance taken as 0 against the tubing's
        "syringe_compliance_main": "0 m^3/Pa", "syringe_compliance_cell": "0 m^3/Pa"}
SPLIT_CHIP = {"width": "${width}", "viscosity": "${viscosity}", "junction_distance": "${junction_distance}"}
# the glass syringe's compliance taken as 0, as in CHIP
TUBING = {"length": "${tube_length}", "viscosity": "${viscosity}", "syringe_compliance": "0 m^3/Pa"}
# PiTubing parameter -> ChipNetwork parameter (``_main`` / ``_cell`` appended where the side matters)
TUBING_IN_CHIP = {"length": "tube_length", "syringe_compliance": "syringe_compliance", "air_volume": "air_volume",
                  "inner_diameter": "tube_inner_diameter", "outer_diameter": "tube_outer_diameter",
                  "youngs_modulus": "tube_youngs_modulus", "poisson": "tube_poisson", "ends": "tube_ends",
                  "viscosity": "viscosity", "p_atm": "p_atm"}
SIDED = ("length", "syringe_compliance", "air_volume")

# The standard connections of the device, in one place: [source, target].
CONNECTIONS = [
    ["controller.q_main_command", "pump_main.q_command"],
    ["controller.q_cell_command", "pump_cell.q_command"],
    ["pump_main.q", "tubing_main.q_in"],
    ["pump_cell.q", "tubing_cell.q_in"],
    # the chip inlets at the tubings' downstream pressure, the tubings drained by the chip's inflow
    ["tubing_main.p_out", "chip.p_main"],
    ["tubing_cell.p_out", "chip.p_cell"],
    ["chip.q_in_main", "tubing_main.q_out"],
    ["chip.q_in_cell", "tubing_cell.q_out"],
    ["controller.command_left", "valve_left.command"],
    ["controller.command_right", "valve_right.command"],
    # the valve pushes fluid (issue 15): chamber pressure on the tip, its driving-point
    # resistance for the valve's implicit fluid damping, the swept flow into the chamber
    ["chip.p_chamber_left", "valve_left.p_gauge"],
    ["chip.p_chamber_right", "valve_right.p_gauge"],
    ["chip.R_chamber_left", "valve_left.R_chamber"],
    ["chip.R_chamber_right", "valve_right.R_chamber"],
    ["valve_left.q_displaced", "chip.q_displaced_left"],
    ["valve_right.q_displaced", "chip.q_displaced_right"],
    ["valve_left.gap", "chip.gap_left"],
    ["valve_right.gap", "chip.gap_right"],
    ["chip.strain_rate", "transport.strain_rate"],
    ["chip.x_stagnation", "transport.x_stagnation"],
    ["chip.y_stagnation", "transport.y_stagnation"],
    ["chip.q_arm_top", "transport.q_arm_top"],
    ["controller.release", "transport.release"],
    ["chip.strain_rate", "cell.strain_rate"],
    ["transport.x", "camera.x"],
    ["transport.y", "camera.y"],
    ["transport.z", "camera.z"],
    ["transport.vx", "camera.vx"],
    ["transport.vy", "camera.vy"],
    ["cell.a", "camera.a"],
    ["cell.b", "camera.b"],
    ["cell.angle", "camera.angle"],
    ["camera.x_meas", "controller.x_meas"],
    ["camera.y_meas", "controller.y_meas"],
    ["camera.found", "controller.found"],
    ["camera.t_meas", "controller.t_meas"],
    ["camera.D_meas", "controller.D_meas"],
]

STRETCHER = {
    "parameters": {
        "width": "100 um",            # cross-slot arm width = depth (4.2, 5.2.2)
        "viscosity": "1 mPa*s",       # water / PBS (appendix G)
        "cell_radius": "5 um",        # 3T3 fibroblast (3.6)
        "tube_length": "100 mm",      # silicone tubing per pump (appendix G estimate)
        "junction_distance": "3 mm",  # T-junction (cell release) to the centre (4.2)
        "valve_gap": "30.2 um",       # mean operating gap of the valves at the bias (commissioning)
    },
    "components": {
        # 250 uL gastight glass syringes (Hamilton 1725 class, 60 mm stroke; the thesis's 4.5
        # suggests small syringes) in pulse fidelity: with the 10 mL syringes the stepper's
        # 40 nL micro-steps lose the cell (scenarios/results/pump_fidelity.md)
        "pump_main": {"type": "components.fluidics.pumps:SyringePump",
                      "parameters": {"syringe_volume": "250 uL", "stroke": "60 mm", "mode": "follow",
                                     "fidelity": "pulse"}},
        "pump_cell": {"type": "components.fluidics.pumps:SyringePump",
                      "parameters": {"syringe_volume": "250 uL", "stroke": "60 mm", "mode": "follow",
                                     "fidelity": "pulse", "seed": 1}},
        "tubing_main": {"type": "components.fluidics.tubing:PiTubing", "parameters": dict(TUBING)},
        "tubing_cell": {"type": "components.fluidics.tubing:PiTubing", "parameters": dict(TUBING)},
        "chip": {"type": "components.fluidics.chip:PressureFedChip", "parameters": dict(SPLIT_CHIP)},
        "valve_left": {"type": "components.valve.valves:MembraneValve", "parameters": dict(SIZED_VALVE)},
        "valve_right": {"type": "components.valve.valves:MembraneValve", "parameters": dict(SIZED_VALVE)},
        "transport": {"type": "components.fluidics.transport:CellTransport",
                      "parameters": {"width": "${width}", "cell_radius": "${cell_radius}",
                                     "junction_distance": "${junction_distance}", "eta": "${viscosity}"}},
        "cell": {"type": "components.cell.reduced:ReducedCell",
                 "parameters": {"cell_type": "fibroblast_3T3", "eta": "${viscosity}", "channel_width": "${width}"}},
        "camera": {"type": "components.camera.camera:Camera",
                   "parameters": {"camera": "bench_60fps", "fidelity": "render"}},
        "controller": {"type": "components.control.controller:TrackerController",
                       "parameters": {"frame_rate": "60 Hz", "latency": "16.667 ms", "law": "pid",
                                      "plant_gain": "auto", "bias_command": "auto",
                                      # the two-way plant's G against e and valve lag (issue 16)
                                      "plant_gain_schedule": "auto", "tau_valve": "auto", "tau_hydraulic": "0 s", "sigma_meas": "0.3 um",
                                      "command_min": "0 V", "command_max": "0.95 V", "delta_max": "0.15 V",
                                      "fill_time": "0.5 s", "q_cell_inject": "0.6 uL/min",
                                      "inject_time": "1 s", "capture_timeout": "8 s", "hold_time": "1 s",
                                      "max_position_error": "20 um",
                                      # e from the commanded flows through a copy of the chip model
                                      # and both valves at the bias (flow_model_valve: the sized
                                      # valve's parameters without initial_*), never the true
                                      # chip.strain_rate; flow_model_valve={} is the chip alone
                                      "strain_rate_source": "model", "flow_model": dict(CHIP),
                                      "flow_model_gap": "${valve_gap}",
                                      "flow_model_valve": {k: v for k, v in SIZED_VALVE.items() if not k.startswith("initial_")}}},
    },
    "connections": CONNECTIONS,
    "setup": ["components.device:check_consistency", "components.control.commissioning:commission"],
}


def _lumped_assembly() -> dict:
    """STRETCHER with the tubing inside the chip network (ChipNetwork, ``include_tubing``)."""
    asm = copy.deepcopy(STRETCHER)
    comps = asm["components"]
    del comps["tubing_main"], comps["tubing_cell"]
    comps["chip"] = {"type": "components.fluidics.chip:ChipNetwork", "parameters": dict(CHIP)}
    asm["connections"] = [["pump_main.q", "chip.q_main"], ["pump_cell.q", "chip.q_cell"]] + \
        [c for c in CONNECTIONS if not any(ref.startswith("tubing_") for ref in c)]
    # the assemblies built on this one replace or re-drive the valves, which the valve-chip
    # e model (the sized voltage-driven membrane valve) would not describe: the chip alone
    comps["controller"]["parameters"].pop("flow_model_valve")
    return asm


# the same device with the tubing lumped into the chip: the base of the assemblies whose setup
# hooks model the chip as one ChipNetwork (current drive, pressure regulator, pneumatic valve)
LUMPED_STRETCHER = _lumped_assembly()


def lumped(raw: dict) -> dict:
    """``raw`` (a resolved scenario) with its tubings folded back into the chip: the one
    ChipNetwork (``include_tubing``) that has the same ODE, for the device models that take the
    chip alone (commissioning's static device and linearised plant).  A scenario without
    ``tubing_main``/``tubing_cell`` feeding a PressureFedChip is returned as it is.

    PiTubing ``length``, ``syringe_compliance`` and ``air_volume`` become the chip's
    ``tube_length_*``, ``syringe_compliance_*`` and ``air_volume_*``; the tube's wall and bore
    (one set for both tubes in ChipNetwork) must agree between the two tubings, and each
    tubing must be one Pi section (``n_segments`` 1) and carry the chip's viscosity."""
    comps = raw.get("components") or {}
    chip = comps.get("chip") or {}
    if not str(chip.get("type", "")).endswith(":PressureFedChip") or not {"tubing_main", "tubing_cell"} <= set(comps):
        return raw
    out = copy.deepcopy(raw)
    params = dict(chip.get("parameters") or {})
    _, chip_si = si_parameters(raw, "chip")
    shared: dict = {}         # the SI values the two tubings must share
    for side in ("main", "cell"):
        name = f"tubing_{side}"
        tp = (comps[name].get("parameters") or {})
        _, tsi = si_parameters(raw, name)
        if int(tsi["n_segments"]) != 1:
            raise ScenarioError(f"components.{name}.parameters.n_segments", tsi["n_segments"],
                                "the lumped chip network holds one Pi section per tube")
        _refuse_mismatch("components.chip.parameters.viscosity", chip_si["viscosity"],
                         f"components.{name}.parameters.viscosity", tsi["viscosity"], "one liquid")
        for key, chip_key in TUBING_IN_CHIP.items():
            if key == "viscosity":
                continue
            if key in SIDED:
                chip_key = f"{chip_key}_{side}"
            elif key in shared and tsi[key] != shared[key]:
                raise ScenarioError(f"components.{name}.parameters.{key}", tp.get(key, tsi[key]),
                                    "the lumped chip network has one tube wall for both tubings")
            shared[key] = tsi[key]
            if key in tp:            # as written; PiTubing's defaults are ChipNetwork's (tests/test_tubing_split.py)
                params[chip_key] = tp[key]
        del out["components"][name]
    out["components"]["chip"] = {**chip, "type": "components.fluidics.chip:ChipNetwork", "parameters": params}
    feeds = {"tubing_main.q_in": "chip.q_main", "tubing_cell.q_in": "chip.q_cell"}
    out["connections"] = [[src, feeds[dst]] if dst in feeds else [src, dst]
                          for src, dst in raw.get("connections") or []
                          if dst in feeds or not (src.startswith("tubing_") or dst.startswith("tubing_"))]
    return out


_SAME = 1e-9   # relative tolerance of "the same value" (values come from the same text)


def _effective_depth(p: dict) -> float:
    return p["depth"] if p["depth"] > 0 else p["width"]


def _refuse_mismatch(a_path: str, a: float, b_path: str, b: float, what: str) -> None:
    if not math.isclose(a, b, rel_tol=_SAME, abs_tol=0.0):
        raise ScenarioError(b_path, None, f"{b:.6g} disagrees with {a_path} = {a:.6g} ({what})")


def check_consistency(raw: dict) -> dict:
    """Setup hook: two components that describe the same physical thing must agree.

    * chip and transport: arm width, depth (0 = width), T-junction distance, and the
      transport's outlet length = the chip's arm length (4.2);
    * cell and transport: the cell model's radius (given or from its cell type) is the
      transport's ``cell_radius``, and the cell fits in the arm (2 R < min(W, H));
    * fluid: the chip's viscosity is the cell's suspending fluid's (``eta``).
    Values are compared in SI after defaults are filled in; a mismatch is a one-line error
    naming both key paths.
    """
    comps = raw.get("components") or {}
    if "chip" in comps and "transport" in comps:
        _, chip = si_parameters(raw, "chip")
        _, tr = si_parameters(raw, "transport")
        base = "components.transport.parameters"
        _refuse_mismatch("components.chip.parameters.width", chip["width"], f"{base}.width", tr["width"],
                         "one cross slot")
        _refuse_mismatch("components.chip.parameters.depth", _effective_depth(chip), f"{base}.depth",
                         _effective_depth(tr), "effective depth")
        _refuse_mismatch("components.chip.parameters.junction_distance", chip["junction_distance"],
                         f"{base}.junction_distance", tr["junction_distance"], "T-junction position")
        _refuse_mismatch("components.chip.parameters.arm_length", chip["arm_length"],
                         f"{base}.outlet_length", tr["outlet_length"], "centre to outlet")
        if "cell" in comps and comps["cell"].get("type", "").startswith("components.cell."):
            from components.cell.reduced import radius_and_modulus

            cls, cell = si_parameters(raw, "cell")
            R, _ = radius_and_modulus(_Params(cell))
            _refuse_mismatch("components.cell (radius)", R, f"{base}.cell_radius", tr["cell_radius"],
                             "one cell")
            if 2.0 * R >= min(tr["width"], _effective_depth(tr)):
                raise ScenarioError(f"{base}.cell_radius", None, f"a cell of diameter {2e6 * R:.3g} um does not "
                                    f"fit in a {1e6 * tr['width']:.3g} um arm")
    if "chip" in comps and "cell" in comps and comps["cell"].get("type", "").startswith("components.cell."):
        _, chip = si_parameters(raw, "chip")
        _, cell = si_parameters(raw, "cell")
        _refuse_mismatch("components.chip.parameters.viscosity", chip["viscosity"],
                         "components.cell.parameters.eta", cell["eta"], "one suspending fluid")
    return raw


class _Params:
    """Attribute access to a parameter dict (what the cell models' helpers expect)."""

    def __init__(self, d: dict):
        self.__dict__.update(d)

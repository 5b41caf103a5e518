"""A small on-chip pneumatic (Quake-type) membrane valve at each outlet (issue 15, item 4b).

Physics (Unger, Chou, Thorsen, Scherer & Quake, Science 288, 113 (2000): a PDMS control
channel crossing the flow channel, the membrane between them pushed into the flow channel by
the control pressure; Studer, Hang, Quake, J. Appl. Phys. 95, 393 (2004): deflection and
closing pressure against membrane geometry and pressure)
-------------------------------------------------------------------------------------------
* Membrane: a PDMS strip of thickness t spanning the control channel width a, clamped at its
  edges, loaded by the pressure difference p_c - p_ch (control channel minus the flow chamber
  below it).  Small-deflection plate theory of a long clamped strip (Timoshenko &
  Woinowsky-Krieger, Theory of Plates and Shells, ch. 1):
      w(y) = w_0 (1 - (2y/a)^2)^2,   w_0 = (p_c - p_ch) a^4 / (384 D),   D = E t^3 / (12 (1 - nu^2))
  mean deflection over the span  w_m = (8/15) w_0 = c_w (p_c - p_ch).
  ASSUMED: linear in pressure up to w_0 ~ t (Studer et al. measured the deflection of such
  membranes growing monotonically with pressure up to closing; the large-deflection
  stiffening above w_0 ~ t is not modelled) and no membrane inertia (plate resonances are
  at MHz).
* Gap: the flow channel of depth h_0 under the membrane is a duct of height
  h = max(h_0 - w_m, h_min), width W_f (the flow channel) and length a; its resistance is the
  chip's (eq. 4.10 over that "land": chip ``valve_land_length = a``, ``valve_land_width = W_f``,
  no off-chip holes).
* Control pressure: the control channel is fed by a pressure regulator of the class of
  components.valve.pressure_regulator (quantised first-order source with Ornstein-Uhlenbeck
  noise, here a 200 mbar channel: resolution 1.2 Pa, stability 1 Pa RMS, tau 10 ms, all
  ASSUMED class values), then a pneumatic low-pass in the control line (a restrictor into a
  buffer volume, tau_line = R_line C_gas; ``line_time_constant``, 0 = none):
      d p_c / dt = (p_reg - p_c) / tau_line,
  stepped exactly for the regulator pressure held over the step.  A bare gas line is far
  faster (0.5 m of 0.5 mm tubing: R C ~ 0.6 ms), so the low-pass is a design element.
* Why the line needs it: the swept flow is a zero of the plant.  Closing the membrane by
  dw changes the outlet's flow by the gap's static effect (dq/dh) dw and sweeps A_m dw/dt
  into the same chamber node, so x_s per control pressure is G_0 (1 + s T_z) / (1 + s tau)
  with T_z = A_m (dx_s/dq_d) / (dx_s/dw) (both static slopes of the chip network; 64 ms
  at 0.5 uL/min, 32 ms at 1.0: T_z ~ 1/q, the gap's effect grows with the flow through it).
  With the regulator's 10 ms alone the plant's gain rises T_z / tau = 6x above ~3 Hz, and a
  controller designed on G_0 is thrown by every command step.  ``line_time_constant: auto``
  (:func:`match_control_line`, a setup hook) sets tau_line = T_z at the geometric mean of the
  first and last hold levels' flows: the line's pole cancels the zero there and the plant is
  G_0 / (1 + s tau_reg), the regulator's lag the controller's ``tau_valve`` models; at the
  ends of the levels the residual is (1 + s T_z) / (1 + s tau_line), T_z / tau_line ~ 0.6-1.6.
* Two-way: the membrane sweeps q_displaced = A_m dw_m/dt (A_m = a W_f, > 0 closing) into the
  flow chamber, and the chamber pressure p_ch pushes back: the membrane is a node compliance
  C_m = A_m c_w.  With the chamber's driving-point resistance R_ch (chip.R_chamber_*) the
  step is implicit Euler,
      w_1 = c_w (p_c1 - p_g - R_ch (A_m (w_1 - w_0)/dt - q_sent)),
  exact for the resistive part and stable at any step (C_m R_ch ~ 0.1 ms).

Interface like components.valve.valves:MembraneValve (so components.control.commissioning
commissions it unchanged): inputs ``command`` (V, the regulator's set point), ``p_gauge``
(chamber pressure), ``R_chamber``; outputs ``gap``, ``q_displaced``, ``control_pressure``;
``fidelity``, ``ideal_dac``, ``dac_update_rate`` as the commissioning asks (the membrane is
always quasi-static; ``quasi_static`` or an ideal DAC only switch the regulator's lag, noise
and quantisation off); ``initial_command``/``initial_p_gauge`` start it in balance.
"""
from __future__ import annotations

import math

from cosim.component import Component, ParameterError, Status
from cosim.errors import ScenarioError
from cosim.variables import input, output, parameter

from components.valve.pressure_regulator import PressureRegulator


class PneumaticValve(Component):
    """Quake-type pressure-actuated membrane valve with its control-pressure regulator."""

    variables = (
        parameter("control_width", "m", 300e-6, "control channel width a = membrane span (assumed)", min=1e-6, max=5e-3),
        parameter("flow_width", "m", 300e-6, "flow channel width W_f under the valve (assumed)", min=1e-6, max=5e-3),
        parameter("channel_depth", "m", 30e-6, "flow channel depth h_0 at the valve (assumed)", min=1e-7, max=1e-3),
        parameter("membrane_thickness", "m", 30e-6, "PDMS membrane thickness t (assumed)", min=1e-7, max=1e-3),
        parameter("membrane_E", "Pa", 1731e3, "PDMS Young's modulus (thesis 4.3.1)", min=1e3, max=1e10),
        parameter("membrane_poisson", "1", 0.49, "PDMS Poisson ratio", min=0.0, max=0.4999),
        parameter("gap_min", "m", 1e-6, "leak gap of a closed valve (= chip leak_gap)", min=1e-9, max=1e-4),
        parameter("full_scale", "Pa", 20e3, "control regulator full scale (200 mbar class, assumed)", min=1.0, max=1e7),
        parameter("command_full_scale", "V", 10.0, "set-point command at full scale (a unit choice for a "
                  "digitally set regulator)", min=1e-3, max=100.0),
        parameter("resolution", "Pa", 1.2, "control regulator set-point step (0.006 % FS, assumed)", min=0.0, max=1e5),
        parameter("time_constant", "s", 10e-3, "regulator lag (assumed)", min=1e-6, max=10.0),
        parameter("line_time_constant", "s", 0.0, "control line low-pass R_line C_gas (0 = none; the assembly's "
                  "auto: matched to the swept-flow zero)", min=0.0, max=10.0),
        parameter("noise_rms", "Pa", 1.0, "control pressure fluctuation (0.005 % FS, assumed)", min=0.0, max=1e5),
        parameter("update_rate", "Hz", 1000.0, "regulator update rate", min=1.0, max=1e7),
        parameter("seed", "1", 0, "seed of the regulator noise", type="integer", min=0, max=4294967295),
        parameter("fidelity", "", "dynamic", "dynamic | quasi_static (regulator lag off)", type="string"),
        parameter("ideal_dac", "", False, "no quantisation and no noise of the regulator", type="boolean"),
        parameter("dac_update_rate", "Hz", -1.0, "accepted for the valve interface (-1/0: regulator's own)",
                  min=-1.0, max=1e8),
        parameter("initial_command", "V", float("nan"), "start in balance at this command (NaN = 0 Pa)",
                  min=-100.0, max=100.0),
        parameter("initial_p_gauge", "Pa", 0.0, "chamber pressure of that initial balance", min=-1e6, max=1e6),
        input("command", "V", 0.0, "control regulator set point (0-10 V)"),
        input("p_gauge", "Pa", 0.0, "flow chamber pressure under the membrane (chip.p_chamber_*)"),
        input("R_chamber", "Pa*s/m^3", 0.0, "chamber driving-point resistance (chip.R_chamber_*; 0 = explicit)"),
        output("gap", "m", 30e-6, "flow duct height h = max(h_0 - w_m, h_min)"),
        output("q_displaced", "m^3/s", 0.0, "flow the membrane sweeps into the chamber, A_m dw_m/dt"),
        output("control_pressure", "Pa", 0.0, "control channel pressure p_c (after the line)"),
        output("deflection", "m", 0.0, "mean membrane deflection w_m"),
    )

    def setup(self):
        p = self.p
        if p.fidelity not in ("dynamic", "quasi_static"):
            raise ParameterError("fidelity", p.fidelity, "must be 'dynamic' or 'quasi_static'")
        if p.gap_min >= p.channel_depth:
            raise ParameterError("gap_min", p.gap_min, "must be smaller than channel_depth")
        D = p.membrane_E * p.membrane_thickness ** 3 / (12.0 * (1.0 - p.membrane_poisson ** 2))
        self.c_w = (8.0 / 15.0) * p.control_width ** 4 / (384.0 * D)       # m/Pa, mean deflection
        self.area = p.control_width * p.flow_width
        ideal = bool(p.ideal_dac)
        self.supply = PressureRegulator(
            f"{self.name}.supply", full_scale=p.full_scale, command_full_scale=p.command_full_scale, resolution=0.0 if ideal else p.resolution,
            time_constant=p.time_constant, noise_rms=0.0 if ideal else p.noise_rms,
            update_rate=p.update_rate, seed=p.seed)
        self.w = 0.0
        self.p_line = 0.0
        if math.isfinite(p.initial_command):
            p0 = self.supply.set_point(p.initial_command)
            self.supply.pressure = self.supply.setpoint = self.p_line = p0
            self.w = self._deflection(p0 - p.initial_p_gauge)
        self._q_mean = 0.0

    def _deflection(self, dp: float) -> float:
        """Mean deflection for a pressure difference, bounded by the leak gap."""
        return min(self.c_w * dp, self.p.channel_depth - self.p.gap_min)

    def _do_step(self, t, dt):
        if dt <= 0:
            return Status.OK
        u = self.input_at(dt)
        if self.p.fidelity == "quasi_static":
            p_c = self.supply.set_point(float(u[0]))
            self.supply.pressure = self.supply.setpoint = self.p_line = p_c
        else:
            self.supply.set_inputs({"command": float(self.u[0])}, {"command": float(self.du[0])})
            self.supply.do_step(t, dt)
            p_reg = self.supply.pressure + self.supply.noise
            tau = self.p.line_time_constant
            self.p_line = p_reg if tau <= 0 else p_reg + (self.p_line - p_reg) * math.exp(-dt / tau)
            p_c = self.p_line
        R = float(u[2]) if math.isfinite(u[2]) and u[2] > 0 else 0.0
        p_g = float(u[1])
        k = self.c_w * R * self.area / dt
        w0 = self.w
        w1 = (self.c_w * (p_c - p_g + R * self._q_mean) + k * w0) / (1.0 + k)   # implicit Euler
        w1 = self._deflection(w1 / self.c_w)
        self.w = w1
        self._q_mean = self.area * (w1 - w0) / dt
        return Status.OK

    def _update_outputs(self):
        p = self.p
        gap = max(p.channel_depth - self.w, p.gap_min)
        self.y[:] = [gap, self._q_mean, self.p_line, self.w]


def swept_flow_zero(raw: dict, q_main: float) -> float:
    """T_z = A_m (dx_s/dq_d) / (dx_s/dw) at main flow ``q_main`` [s] (module docstring): the
    chip's static slopes by central differences about both gaps at ``parameters.valve_gap``
    (the left side; the cross slot is mirror symmetric), its exact 100 s step settling them."""
    from components.control.commissioning import si_value
    from cosim.scenario import given_parameters

    gap = si_value((raw.get("parameters") or {}).get("valve_gap"), "m", "parameters.valve_gap")
    ccls, cp = given_parameters(raw, "chip")
    vspec = raw["components"]["valve_left"]
    given = {k: v for k, v in (vspec.get("parameters") or {}).items() if v != "auto"}
    vcls, vp = given_parameters({"components": {"valve_left": {**vspec, "parameters": given}}}, "valve_left")
    area = vcls("valve_left", **vp).area

    def xs(gap_left, q_d):
        chip = ccls("chip", **cp)
        chip.set_inputs(dict(q_main=q_main, q_cell=0.0, gap_left=gap_left, gap_right=gap, q_displaced_left=q_d))
        chip.do_step(0.0, 100.0)
        return chip.get_outputs()["x_stagnation"]
    dq, dh = 1e-3 * q_main, 1e-3 * gap
    per_flow = (xs(gap, dq) - xs(gap, -dq)) / (2 * dq)
    per_closing = -(xs(gap + dh, 0.0) - xs(gap - dh, 0.0)) / (2 * dh)
    return area * per_flow / per_closing


def match_control_line(raw: dict) -> dict:
    """Setup hook: each pneumatic valve's ``line_time_constant: auto`` becomes T_z at the
    geometric mean of the first and last hold levels' main flows (module docstring)."""
    from components.control.commissioning import controller_parameters
    from components.control.supervisor import parse_levels

    comps = raw.get("components") or {}
    names = [n for n in ("valve_left", "valve_right")
             if ((comps.get(n) or {}).get("parameters") or {}).get("line_time_constant") == "auto"]
    if not names:
        return raw
    if "controller" not in comps:
        raise ScenarioError(f"components.{names[0]}.parameters.line_time_constant", "auto",
                            "needs a controller (its hold levels set the flow it is matched at)")
    ctrl = controller_parameters(raw)
    qs = [q * ctrl["level_scale"] for q, _ in parse_levels(ctrl["levels"])]
    q = math.sqrt(qs[0] * qs[-1])
    tau = swept_flow_zero(raw, q)
    for n in names:
        comps[n]["parameters"]["line_time_constant"] = f"{tau:.6g} s"
    raw.setdefault("derived", {})["control_line"] = {"q_main_m3_per_s": f"{q:.6g}", "T_z_s": f"{tau:.6g}"}
    return raw


def _pneumatic_assembly() -> dict:
    """The standard stretcher with PneumaticValve at both outlets (scenario
    hold_and_ramp_pneumatic.yaml): the chip's valve land is the 300 x 300 um flow section
    under the membrane, no off-chip holes, design gap 17.6 um (the standard valve's
    resistance at its 30.2 um operating gap, so e per flow is the same).  Regulators of this
    class are set digitally (USB), so the controller's command is a set-point unit, scaled
    20 kPa per 0.4 V: the controller then sees a plant gain of the voice coil's order (-185
    against -188 um/V) and its tuning, made in volts for that gain, applies unchanged; the
    least step is the regulator's own 1.2 Pa (no DAC in this path).  The control lines'
    low-pass is matched to the swept-flow zero at setup (``match_control_line``), so the
    controller's ``tau_valve`` is the regulator's 10 ms."""
    import copy

    from components.device import LUMPED_STRETCHER

    asm = copy.deepcopy(LUMPED_STRETCHER)
    asm["parameters"]["valve_gap"] = "17.6 um"
    chip = {"valve_land_length": "300 um", "valve_land_width": "300 um", "valve_hole_length": "0 m"}
    asm["components"]["chip"]["parameters"].update(chip)
    ctrl = asm["components"]["controller"]["parameters"]
    ctrl["flow_model"] = {**ctrl["flow_model"], **chip}
    for side in ("left", "right"):
        asm["components"][f"valve_{side}"] = {
            "type": "components.valve.pneumatic_valve:PneumaticValve",
            "parameters": {"command_full_scale": "0.4 V", "line_time_constant": "auto", "initial_command": "auto",
                           "initial_p_gauge": "auto", "seed": 21 if side == "left" else 22}}
    ctrl.update({"command_min": "0 V", "command_max": "0.4 V", "tau_valve": "10 ms"})
    asm["setup"] = ["components.device:check_consistency", "components.valve.pneumatic_valve:match_control_line",
                    "components.control.commissioning:commission"]
    ctrl.pop("plant_gain_schedule", None)     # G(e) is linearised for the voice-coil valve only
    return asm


PNEUMATIC_STRETCHER = _pneumatic_assembly()

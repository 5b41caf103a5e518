name: valve_linearity_open_loop_dual
description: >
  Open-loop quasi-static characteristic of the linear DUAL valve of hold_and_ramp_dual.yaml
  (fig. 5.27, components.valve.valves:DualValve: one actuator, gap_left = h_c + x, gap_right =
  h_c - x, centre gap 30 um, the same sized voice coil), issue 8 part 2.  The one command
  is command_left (= the controller's command_differential = delta); command_right is an
  unconnected placeholder (names shared with valve_linearity_open_loop.yaml).  The
  quasi-static characteristic is `python -m components.valve.linearity
  scenarios/valve_linearity_open_loop_dual.yaml` (steady solve; a time run reads a transient).
  Summary: final values after 8 s.
assembly: components.device:STRETCHER
duration: 8 s
seed: 0
master: {type: gauss_seidel, step: 1 ms, extrapolation: 0}
components:
  pump_cell: null
  transport: null
  cell: null
  camera: null
  controller: null
  pump_main:
    parameters: {mode: profile, profile: [{t: 0 s, q: 0.5 uL/min}]}
  command_left:
    type: components.signals:VoltageProfile
    parameters: {profile: 0 V}
  command_right:
    type: components.signals:VoltageProfile
    parameters: {profile: 0 V}
  valve_left: null
  valve_right: null
  valve:
    type: components.valve.valves:DualValve
    # the dual valve's two-way sized coil (cosim size-actuator scenarios/specs/size_actuator_dual.yaml),
    # as hold_and_ramp_dual.yaml
    parameters: {actuator: A12-17-000A, force_constant: 0.2946 N/A, resistance: 4 ohm,
                 inductance: 0.4 mH, moving_mass: 3.5 g, amplifier_gain: 0.0341,
                 gap_centre: 30 um}
connections:
  - [command_left.command, valve.command]
  - [chip.p_chamber_left, valve.p_gauge_left]          # two-way valve-fluid interface
  - [chip.p_chamber_right, valve.p_gauge_right]
  - [chip.R_chamber_left, valve.R_chamber_left]
  - [chip.R_chamber_right, valve.R_chamber_right]
  - [valve.q_displaced_left, chip.q_displaced_left]
  - [valve.q_displaced_right, chip.q_displaced_right]
  - [valve.gap_left, chip.gap_left]
  - [valve.gap_right, chip.gap_right]
outputs: [chip.p_inlet, chip.strain_rate, chip.x_stagnation, chip.q_outlet_left, chip.q_outlet_right,
          chip.R_valve_left, chip.R_valve_right, valve.gap_left, valve.gap_right]
summary:
  x_stagnation: {of: chip.x_stagnation, reduce: final}
  strain_rate: {of: chip.strain_rate, reduce: final}
  p_inlet: {of: chip.p_inlet, reduce: final}
  R_left: {of: chip.R_valve_left, reduce: final}
  R_right: {of: chip.R_valve_right, reduce: final}
  q_left: {of: chip.q_outlet_left, reduce: final}
  q_right: {of: chip.q_outlet_right, reduce: final}
  gap_left: {of: valve.gap_left, reduce: final}
  gap_right: {of: valve.gap_right, reduce: final}

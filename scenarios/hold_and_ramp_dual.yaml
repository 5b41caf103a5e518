name: hold_and_ramp_dual
description: >
  hold_and_ramp with the linear dual valve of fig. 5.27 (components.valve.valves:DualValve: one
  actuator, two membranes, gap_left = h_c + x, gap_right = h_c - x) instead of the two
  membrane valves.  The coil and drive are the two-way sized ones of hold_and_ramp.yaml
  (A12-17 class re-wound: 0.2946 N/A, 4 ohm, 3.5 g, 0.0341 V/V, no guide spring; cosim
  size-actuator --spec scenarios/specs/size_actuator_dual.yaml judges them for the dual valve): the
  bench coil and 2118 N/m guide spring this file had (0.46 N per command volt) throw x_s 34 um
  within 1 ms per 1 mV step against the 0.43 um of their static gain, and the cell was never
  captured.  Centre gap 30 um (the bias gap, same operating point); no bias force (the
  mirror-symmetric chambers cancel at x = 0).  The controller drives it through its
  command_differential output (dual_bias + delta); dual_bias and G = d xs / d command are
  commissioned at setup (components.control.commissioning).  LQG law, tuning, capture and
  levels as the other valve alternatives (hold_and_ramp_current_drive.yaml).
assembly: components.device:STRETCHER
duration: 13 s
seed: 0
master: {type: gauss_seidel, step: 1 ms, extrapolation: 0}
components:
  valve_left: null
  valve_right: null
  valve:
    type: components.valve.valves:DualValve
    parameters: {actuator: A12-17-000A, force_constant: 0.2946 N/A, resistance: 4 ohm,
                 inductance: 0.4 mH, moving_mass: 3.5 g, amplifier_gain: 0.0341,
                 gap_centre: 30 um, viscosity: "${viscosity}"}
  transport:
    # neutrally buoyant (density-matched buffer): sedimentation, on by default, is studied in classify
    parameters: {x0: 1 um, settling_velocity: 0 m/s}
  camera:
    parameters: {camera: bench_60fps, fidelity: render, seed: 2, roi_width: 256, roi_height: 240}
  controller:
    parameters:
      law: lqg
      tuning: scenarios/tuned/hold_and_ramp.yaml
      capture_eT: 0.3
      q_cell_inject: 0.3 uL/min
      bias_command: 0 V
      command_min: -1 V
      command_max: 1 V
      dual_bias: auto
      # G(e) and the valve lag are linearised for two membrane valves only: one G; the lag of
      # the two-valve sized coil (its step response is flat from 1 ms: x_s 0.1878 um per mV
      # at 1 ms and at 0.5 s, static G 0.1896 um/mV)
      plant_gain_schedule: []
      tau_valve: 0.1 ms
      tau_hydraulic: 0 s
      command_max_dual: 0.1 V
      levels:
        - {q: 0.5 uL/min, hold: 1.5 s}
        - {q: 0.75 uL/min, hold: 1.5 s}
        - {q: 1.0 uL/min, hold: 1.5 s}
        - {q: 1.15 uL/min, hold: 1.5 s}
        - {q: 1.3 uL/min, hold: 1.5 s}
connections:
  - [controller.command_differential, valve.command]
  - [chip.p_chamber_left, valve.p_gauge_left]          # two-way valve-fluid interface
  - [chip.p_chamber_right, valve.p_gauge_right]
  - [chip.R_chamber_left, valve.R_chamber_left]
  - [chip.R_chamber_right, valve.R_chamber_right]
  - [valve.q_displaced_left, chip.q_displaced_left]
  - [valve.q_displaced_right, chip.q_displaced_right]
  - [valve.gap_left, chip.gap_left]
  - [valve.gap_right, chip.gap_right]
outputs: [transport.x, transport.y, controller.x_est, controller.y_est, controller.xs_est,
          controller.phase, controller.lost, controller.loss_reason, controller.loss_time,
          controller.loss_strain_rate, controller.capture_time, controller.level,
          controller.delta, controller.saturated, controller.highest_strain_rate_held,
          controller.command_differential, valve.gap_left, valve.gap_right, valve.conductance_total, chip.p_inlet, chip.p_centre, chip.p_valve_left,
          chip.p_valve_right, chip.strain_rate, chip.x_stagnation, chip.y_stagnation,
          cell.D, camera.D_meas, camera.found, pump_main.volume, pump_cell.volume,
          chip.volume_out, chip.volume_stored, chip.volume_displaced]
record_every: 1
summary:
  strain_rate_max: {of: chip.strain_rate, reduce: max}
  hook: components.studies.hold_and_ramp_report:summarise
report: components.studies.hold_and_ramp_report:report

name: air_bubble_tubing_scenario
description: >
  hold_and_ramp.yaml (issue 8, air_bubble (a)) with a gas bubble trapped in the main tubing
  (components.fluidics.bubble:TubingBubble, isothermal compliance V0 p_atm / (p_atm + p)^2,
  fed into the main tubing's pump-end node, components.fluidics.tubing:PiTubing ``compliance``):
  the same assembly (components.device:STRETCHER), disturbances, camera, controller and ramp.
  The syringes are the 10 mL plastic ones (8e-14 m^3/Pa each, the value this study has used
  since issue 8, when the tubing was inside components.fluidics.chip:CompliantChipNetwork).
assembly: components.device:STRETCHER
duration: 12 s
seed: 0
master: {type: gauss_seidel, step: 1 ms, extrapolation: 0}
components:
  tubing_main:
    parameters: {syringe_compliance: 8e-14 m^3/Pa}
  tubing_cell:
    parameters: {syringe_compliance: 8e-14 m^3/Pa}
  bubble:
    type: components.fluidics.bubble:TubingBubble
    parameters: {volume: 1 uL}
  valve_right:
    parameters: {resistance_factor: 0.005}
  transport:
    # neutrally buoyant (density-matched buffer): sedimentation, on by default, is studied in classify
    parameters: {x0: 1 um, settling_velocity: 0 m/s}
  camera:
    parameters: {camera: bench_60fps, fidelity: render, seed: 2, roi_width: 256, roi_height: 240}
  controller:
    parameters:
      law: pid
      tuning: scenarios/tuned/hold_and_ramp.yaml
      levels:
        - {q: 0.5 uL/min, hold: 1.5 s}
        - {q: 0.75 uL/min, hold: 1.5 s}
        - {q: 1.0 uL/min, hold: 1.5 s}
        - {q: 1.5 uL/min, hold: 1.5 s}
        - {q: 2.0 uL/min, hold: 1.5 s}
connections:
  - [bubble.compliance, tubing_main.compliance]
  - [tubing_main.p_in, bubble.p_gauge]
outputs: [bubble.compliance, tubing_main.p_in, transport.x, transport.y, controller.x_est, controller.y_est, controller.xs_est,
          controller.phase, controller.lost, controller.loss_reason, controller.loss_time,
          controller.loss_strain_rate, controller.capture_time, controller.level,
          controller.delta, controller.saturated, controller.highest_strain_rate_held,
          controller.command_left, controller.command_right,
          valve_left.gap, valve_right.gap, chip.p_inlet, chip.p_centre, chip.p_valve_left,
          chip.p_valve_right, chip.strain_rate, chip.x_stagnation, chip.y_stagnation,
          cell.D, camera.D_meas, camera.found, pump_main.volume, pump_cell.volume,
          chip.volume_out, chip.volume_stored, chip.volume_displaced, chip.volume_pumped,
          tubing_main.volume_stored, tubing_cell.volume_stored, tubing_main.volume_out, tubing_cell.volume_out]
record_every: 1
summary:
  strain_rate_max: {of: chip.strain_rate, reduce: max}
  hook: components.studies.hold_and_ramp_report:summarise
report: components.studies.hold_and_ramp_report:report

name: hold_and_ramp
description: >
  The whole device (components.device:STRETCHER, issue 7) in a configuration that HOLDS the
  cell: the standard cross-slot stretcher (100 um arms, sized voice-coil valves) captures a
  3T3 fibroblast, holds it and ramps the main flow up from 0.5 uL/min.  Disturbances: the
  cell is released 1 um off the dividing streamline and the right coil's resistance is
  0.5 % high (inside the +-12.5 % tolerance), so the controller has a real stagnation-point
  offset to trim.  Valve bias, plant gain, its schedule against e (the two-way valve's G falls
  with the flow; linearised at the gaps of a hold, which the membrane's 13-25 s slow mode
  keeps near the first level's balance) and the valve lag are commissioned at setup from the
  chip and valve models (components.control.commissioning).  Control (issue 16): the scheduled
  law (scenarios/tuned/hold_and_ramp.yaml: the predictor LQG below 30 1/s, the robust law above,
  both for true/model G 0.7-1.3), e estimated from the commanded flows through the chip and
  valve model (never read from the chip), capture at e T = 0.3, then constant-level holds up to
  the 60 fps envelope: 51.67 1/s held 5 s with the true G 0.7, 1.0 and 1.3 x the model's
  (`cosim envelope`, scenarios/results/envelope.md); the top level, 1.379 uL/min, is 51.67 1/s
  by the model.
assembly: components.device:STRETCHER
duration: 16 s
seed: 0
master: {type: hybrid, step: 50 ms, tolerance: 1e-3, method: Rodas}   # transport and cell co-integrated, steps at events (session 7); RODAS4: 0.018 um RMS from the reference against Radau's 0.021 um, 0.80x its simulation CPU (BENCHMARKS.md, issue 14 session 8)
components:
  valve_right:
    parameters: {resistance_factor: 0.005}
  transport:
    # neutrally buoyant (density-matched buffer): sedimentation, on by default, is studied by
    # cosim classify (scenarios/results/classify.md)
    parameters: {x0: 1 um, settling_velocity: 0 m/s}
  camera:
    parameters: {camera: bench_60fps, fidelity: render, seed: 2, roi_width: 256, roi_height: 240}
  controller:
    parameters:
      law: scheduled
      tuning: scenarios/tuned/hold_and_ramp.yaml
      capture_eT: 0.3                # capture at e T = 0.3, then ramp
      q_cell_inject: 0.3 uL/min      # the thesis's 0.6 on top of the capture flow loses the cell
                                     # before capture (COVARIANCE at 3.43 s, e = 19.8 1/s)
      levels:                        # constant-level holds up to the 60 fps envelope (51.67 1/s)
        - {q: 0.5 uL/min, hold: 1.5 s}
        - {q: 0.585 uL/min, hold: 1.5 s}
        - {q: 0.684 uL/min, hold: 1.5 s}
        - {q: 0.8 uL/min, hold: 1.5 s}
        - {q: 0.934 uL/min, hold: 1.5 s}
        - {q: 1.093 uL/min, hold: 1.5 s}
        - {q: 1.379 uL/min, hold: 1.5 s}
outputs: [transport.x, transport.y, controller.x_est, controller.y_est, controller.xs_est,
          controller.phase, controller.lost, controller.loss_reason, controller.loss_time,
          controller.loss_strain_rate, controller.capture_time, controller.level,
          controller.delta, controller.saturated, controller.highest_strain_rate_held,
          controller.command_left, controller.command_right, controller.strain_rate_est,
          valve_left.gap, valve_right.gap, chip.p_inlet, chip.p_centre, chip.p_valve_left,
          chip.p_valve_right, chip.strain_rate, chip.strain, chip.x_stagnation, chip.y_stagnation,
          cell.D, cell.D_x, camera.D_meas, camera.D_abs, camera.found, pump_main.volume, pump_cell.volume,
          chip.volume_out, chip.volume_stored, chip.volume_displaced, chip.volume_pumped,
          tubing_main.volume_stored, tubing_cell.volume_stored, tubing_main.volume_out, tubing_cell.volume_out]
record_every: 1
summary:
  strain_rate_max: {of: chip.strain_rate, reduce: max}
  hook: components.studies.hold_and_ramp_report:summarise
report: components.studies.hold_and_ramp_report:report

name: hold_and_ramp_fsi
description: >
  The main job (hold_and_ramp.yaml, same assembly, disturbances, controller and levels) with
  the FULL 2D neo-Hookean FSI cell (components.cell.fsi:FullCell, n_arc = 8, box of 30 R) in
  place of the reduced one, and the reduced cell alongside on the same strain rate for
  comparison.  Quasi-steady, not transient: the cell relaxes in eta/G = 2.6 us (water,
  G = 380 Pa), 6400 times faster than the 60 fps frame, so at every frame the cell is in its
  steady shape for the current strain rate; the FSI is re-solved at each frame instant
  (update_period = the frame period, sample and hold: the camera sees nothing in between)
  when Ca has changed by more than 0.1 %, warm-started from the previous frame's shape.
assembly: components.device:STRETCHER
duration: 13 s
seed: 0
master: {type: gauss_seidel, step: 1 ms, extrapolation: 0}
components:
  valve_right:
    parameters: {resistance_factor: 0.005}
  transport:
    # neutrally buoyant (density-matched buffer): sedimentation, on by default, is studied by
    # cosim classify (scenarios/results/classify.md)
    parameters: {x0: 1 um, settling_velocity: 0 m/s}
  cell:
    type: components.cell.fsi:FullCell
    parameters: {cell_type: fibroblast_3T3, eta: "${viscosity}", n_arc: 8, box: 30,
                 update_period: 16.667 ms, ca_rtol: 0.001}
  cell_reduced:
    type: components.cell.reduced:ReducedCell
    parameters: {cell_type: fibroblast_3T3, eta: "${viscosity}"}
  camera:
    parameters: {camera: bench_60fps, fidelity: render, seed: 2, roi_width: 256, roi_height: 240}
  controller:
    parameters:
      law: lqg
      tuning: scenarios/tuned/hold_and_ramp.yaml
      capture_eT: 0.3                # capture at e T = 0.3, then ramp
      q_cell_inject: 0.3 uL/min      # as hold_and_ramp.yaml
      levels:                        # as hold_and_ramp.yaml (up to the 60 fps envelope there)
        - {q: 0.5 uL/min, hold: 1.5 s}
        - {q: 0.57 uL/min, hold: 1.5 s}
        - {q: 0.64 uL/min, hold: 1.5 s}
        - {q: 0.71 uL/min, hold: 1.5 s}
        - {q: 0.79 uL/min, hold: 1.5 s}
connections:
  - [chip.strain_rate, cell_reduced.strain_rate]
outputs: [cell_reduced.D, transport.x, transport.y, controller.x_est, controller.y_est, controller.xs_est,
          controller.phase, controller.lost, controller.loss_reason, controller.loss_time,
          controller.loss_strain_rate, controller.capture_time, controller.level,
          controller.delta, controller.saturated, controller.highest_strain_rate_held,
          controller.command_left, controller.command_right, controller.strain_rate_est,
          valve_left.gap, valve_right.gap, chip.p_inlet, chip.p_centre, chip.p_valve_left,
          chip.p_valve_right, chip.strain_rate, chip.x_stagnation, chip.y_stagnation,
          cell.D, cell.D_x, camera.D_meas, camera.D_abs, camera.found, pump_main.volume, pump_cell.volume,
          chip.volume_out, chip.volume_stored, chip.volume_displaced]
record_every: 1
summary:
  strain_rate_max: {of: chip.strain_rate, reduce: max}
  D_full_max: {of: cell.D, reduce: max}
  D_reduced_max: {of: cell_reduced.D, reduce: max}
  hook: components.studies.hold_and_ramp_report:summarise

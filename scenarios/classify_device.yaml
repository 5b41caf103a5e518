name: classify_device
description: >
  One cell through the whole device for `cosim classify` (issue 17): the standard stretcher
  (components.device:STRETCHER, as the main job hold_and_ramp.yaml: pumps, chip with tubing,
  the sized membrane valves, transport, reduced cell, camera at 60 fps; the main job's
  LQG law, capture at e T = 0.3, 0.3 uL/min cell flow during injection) with a
  real cell: sedimentation on (Stokes, components/fluidics/transport.py), the camera
  refocused once on the arriving cell, size, modulus and resting asphericity set per cell by
  the study (components/cell/population.py).  After capture and a 1 s hold at the operating
  point (0.5 uL/min, the baseline, continued for 0.5 s into the modulation) the main flow is
  modulated: 1.0 uL/min for 1 s, back to 0.5, up and down again (the run ends 2 s into it).  The summary hook fits each cell's compliance dD/de over the
  hold and the first T seconds of the modulation (components/studies/classify.py).  Found
  while building it: a 0.25 s square wave is filtered to +-3 1/s by the ~0.6 s hydraulic
  time constant (water); 1.5 uL/min as the first level (capture and hold at e ~ 44 1/s, then
  0.5 / 1.5) lost 4 of 4 cells.  Camera: calibrated
  ideal mode, brightfield.
assembly: components.device:STRETCHER
duration: 7.5 s                 # capture at ~4.4 s, hold 1 s, modulation to T = 2 s
seed: 0
master: {type: gauss_seidel, step: 1 ms, extrapolation: 0}
components:
  valve_right:
    parameters: {resistance_factor: 0.005}
  transport:
    parameters: {x0: 1 um}
  camera:
    parameters: {camera: bench_60fps, fidelity: ideal, contrast: brightfield, seed: 2, roi_width: 256,
                 roi_height: 240, focus_on_arrival: 1}
  controller:
    parameters:
      law: lqg
      tuning: scenarios/tuned/hold_and_ramp.yaml
      capture_eT: 0.3                # as the main job (hold_and_ramp.yaml)
      q_cell_inject: 0.3 uL/min
      levels:   # the first level is also the capture and hold flow
        - {q: 0.5 uL/min, hold: 0.5 s}
        - {q: 1.0 uL/min, hold: 1 s}
        - {q: 0.5 uL/min, hold: 1 s}
        - {q: 1.0 uL/min, hold: 1 s}
        - {q: 0.5 uL/min, hold: 1 s}
outputs: [transport.x, transport.y, transport.z, transport.vx, transport.vy, cell.a, cell.b, cell.angle, controller.phase, controller.lost, controller.loss_reason,
          controller.level, controller.strain_rate_est, chip.strain_rate, cell.D, cell.D_x, camera.D_meas, camera.D_abs,
          camera.angle_meas, camera.found, camera.t_meas, pump_main.volume, pump_cell.volume,
          chip.volume_out, chip.volume_stored]
record_every: 1
summary:
  hook: components.studies.classify:summarise

# Study (cosim sweep scenarios/valve_linearity.yaml --out results/sweeps/valve_linearity --workers 2):
# issue 8 part 2, the closed-loop half: the two-membrane-valve prototype (hold_and_ramp.yaml)
# against the linear dual valve of fig. 5.27 (hold_and_ramp_dual.yaml) under the SAME tuned
# LQG schedule (scenarios/tuned/hold_and_ramp.yaml, each scenario with its own identified
# plant gain G), at the bench's 60 fps and at 1000 fps (Kodak SR, brightfield, 256 x 120 px
# ROI, one-frame latency: as in camera_rate.yaml) where the camera no longer limits and the
# valve might.  The per-point 'base' parameter (cosim sweep) swaps the scenario.  Camera
# fidelity ideal (calibrated noise).  The quasi-static, open-loop half (displacement per unit
# command, linearity over the stroke, total conductance variation) is
# valve_linearity_open_loop_study.yaml.
name: valve_linearity
description: prototype vs dual valve, same tuned LQG schedule -> highest held strain rate, position error
base: hold_and_ramp.yaml
method: list
set:
  duration: 11.5 s
  components.controller.parameters.law: lqg     # pinned: the main job's law before session 12 (scheduled since)
  components.camera.parameters.fidelity: ideal
  components.camera.parameters.roi_width: 256
  components.camera.parameters.roi_height: 120
  components.controller.parameters.fov_half_x: 79.36 um
  components.controller.parameters.fov_half_y: 37.2 um
  components.controller.parameters.levels:
    - {q: 0.5 uL/min, hold: 1.0 s}
    - {q: 0.75 uL/min, hold: 1.0 s}
    - {q: 1.0 uL/min, hold: 1.0 s}
    - {q: 2.0 uL/min, hold: 1.0 s}
    - {q: 4.0 uL/min, hold: 1.0 s}
    - {q: 8.0 uL/min, hold: 1.0 s}
parameters:
  - key: base
    name: valve
    values: [hold_and_ramp.yaml, hold_and_ramp_dual.yaml, hold_and_ramp.yaml, hold_and_ramp_dual.yaml]
  - key: components.camera.parameters.camera
    name: camera
    values: [bench_60fps, bench_60fps, kodak_sr_1000, kodak_sr_1000]
  - key: components.camera.parameters.contrast
    name: contrast
    values: [fluorescent, fluorescent, brightfield, brightfield]
  - key: components.camera.parameters.exposure
    name: exposure
    values: [2 ms, 2 ms, 50 us, 50 us]
  - key: components.controller.parameters.frame_rate
    name: frame_rate
    values: [60 Hz, 60 Hz, 1000 Hz, 1000 Hz]
  - key: components.controller.parameters.latency
    name: latency
    values: [16.667 ms, 16.667 ms, 1 ms, 1 ms]
outputs: [status, highest_strain_rate_held_per_s, position_error_rms_um, loss_reason,
          loss_strain_rate_per_s, strain_rate_max, volume_error_rel]
analysis:
  best: {kind: argmax, of: highest_strain_rate_held_per_s}

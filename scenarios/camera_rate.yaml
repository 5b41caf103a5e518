# Study (cosim sweep scenarios/camera_rate.yaml --out results/sweeps/camera_rate --workers 2):
# issue 8 part 4 / issue 7 point 6.  Highest holdable strain rate and the D resolution against
# the camera frame rate (15, 60, 500, 1000 fps) and the exposure (50 us, 1 ms), full-device
# runs of hold_and_ramp.yaml (pumps, chip, sized valves, transport, reduced cell, tracker-
# controller + supervisor).
#
# One camera for every point: the Kodak Motion Corder SR (kodak_sr_1000) in BRIGHTFIELD
# (thesis 5.2: the high-speed camera could not see the fluorescent cells at 1/20000 s -
# camera_noise.json has found_fraction 0 for kodak/fluorescent, which was one cause of the
# NEVER_ARRIVED of the first attempt), run at the swept rate with a 256 px wide ROI, 240 rows
# up to 500 fps and 120 rows at 1000 fps (the SR's field is 512 x 240 at 500 fps and
# 512 x 120 at 1000 fps, thesis 4.4: the bench ROI of 256 x 240 does not fit at 1000 fps).
# The tracker's field of view is that ROI (+-79 um x +-74 / +-37 um at 0.62 um/px).
# (A first run with 120 rows at every rate lost the cell at 15 fps on arrival: FIELD_OF_VIEW,
# the cell crosses a 74 um high field in ~2 frames.)  The controller runs at the camera rate with a
# one-frame latency (controller.latency = 1/fps; camera latency 0 = one frame period).
# Camera fidelity IDEAL (the calibrated centroid / D noise of camera_noise.json, no
# rendering), so the D resolution here does not depend on the exposure (the ideal model has
# no motion blur of the shape; the render camera would be needed for that).  Gains: the 60
# fps tuned PID schedule at every rate (conservative for the fast cameras).
name: camera_rate
description: frame rate x exposure -> highest held strain rate, D at the hold levels
base: hold_and_ramp.yaml
method: list
set:
  duration: 11.5 s
  components.controller.parameters.law: lqg     # pinned: the main job's law before session 12 (scheduled since)
  components.camera.parameters.camera: kodak_sr_1000
  components.camera.parameters.contrast: brightfield
  components.camera.parameters.fidelity: ideal
  components.camera.parameters.roi_width: 256
  components.controller.parameters.fov_half_x: 79.36 um
  components.controller.parameters.levels:
    - {q: 0.5 uL/min, hold: 1.0 s}
    - {q: 1.0 uL/min, hold: 1.0 s}
    - {q: 2.0 uL/min, hold: 1.0 s}
    - {q: 4.0 uL/min, hold: 1.0 s}
    - {q: 8.0 uL/min, hold: 1.0 s}
    - {q: 16.0 uL/min, hold: 1.0 s}
parameters:
  - key: components.camera.parameters.frame_rate
    name: frame_rate
    values: [15 Hz, 15 Hz, 60 Hz, 60 Hz, 500 Hz, 500 Hz, 1000 Hz, 1000 Hz]
    also: [components.controller.parameters.frame_rate]
  - key: components.controller.parameters.latency
    name: latency
    values: [66.667 ms, 66.667 ms, 16.667 ms, 16.667 ms, 2 ms, 2 ms, 1 ms, 1 ms]
  - key: components.camera.parameters.exposure
    name: exposure
    values: [50 us, 1 ms, 50 us, 1 ms, 50 us, 1 ms, 50 us, 1 ms]
  - key: components.camera.parameters.roi_height
    name: roi_height
    values: [240, 240, 240, 240, 240, 240, 120, 120]
  - key: components.controller.parameters.fov_half_y
    name: fov_half_y
    values: [74.4 um, 74.4 um, 74.4 um, 74.4 um, 74.4 um, 74.4 um, 37.2 um, 37.2 um]
outputs: [status, highest_strain_rate_held_per_s, position_error_rms_um, loss_reason,
          loss_strain_rate_per_s, capture_time_s,
          D_at_hold_levels.-1.D, D_at_hold_levels.-1.strain_rate, D_at_hold_levels.-1.D_sigma_frame,
          D_at_hold_levels.0.D, D_at_hold_levels.0.D_sigma_frame, D_at_hold_levels.0.D_sigma_mean]
analysis:
  e_held_vs_fps: {kind: max, of: highest_strain_rate_held_per_s, by: frame_rate}
  best: {kind: argmax, of: highest_strain_rate_held_per_s}

# Study (cosim sweep scenarios/design_space.yaml --out results/sweeps/design_space --workers 2,
# and the same for design_space_stiff.yaml): issue 8 part 5.  Arm width, main flow and
# viscosity, Latin hypercube (12 points, seed 0) over the box the thesis discusses (sections
# 3.8 and 6: 50 um arms, 10 mm/s, 0.01 Pa s dextran recommended).  Each point runs the whole
# device of hold_and_ramp.yaml (square arms, depth = width) with ONE hold level at the
# point's flow q = level_scale x 1 uL/min (the supervisor captures at that flow and holds
# 2 s), the bench's 60 fps camera (ideal fidelity: calibrated noise) and the 60-fps tuned PID.
# Width and viscosity are the assembly's parameters (chip, transport, valves, cell), so every
# point is commissioned for its own width (bias and plant gain; the first digest, before
# issue 13, used the 100 um plant gain at every width).
# This file: the STIFF fibroblast (G = 380 Pa); design_space.yaml: 38 Pa, same points.
# Mean velocity v = q / W^2 and Re = rho v W / eta = rho q / (W eta) are computed per point in
# scenarios/results/design_space.md; points with Re >= 1 are excluded from the map (the box
# reaches Re 2.7 at its 50 um / 1 mPa s / 8 uL/min corner).
name: design_space_stiff
description: width x flow x viscosity -> held?, D of a stiff cell (pair with design_space)
base: hold_and_ramp.yaml
method: lhs
samples: 12
seed: 0
set:
  duration: 10 s
  components.controller.parameters.law: lqg     # pinned: the main job's law before session 12 (scheduled since)
  components.cell.parameters.G: 380 Pa
  components.camera.parameters.fidelity: ideal
  components.controller.parameters.capture_timeout: 6 s
  components.controller.parameters.hold_time: 0.5 s
  # the drive re-sized for the box (issue 15 re-run): with the sized coil's 0.0341 V/V drive
  # 7 of the 12 points cannot hold the 30.2 um gap against their chamber pressure within
  # 0-0.95 V (commissioning refuses them); 0.35 V/V reaches all 12 (10x coarser DAC step)
  components.valve_left.parameters.amplifier_gain: 0.35
  components.valve_right.parameters.amplifier_gain: 0.35
  components.controller.parameters.levels:
    - {q: 1 uL/min, hold: 2 s}
parameters:
  - key: parameters.width
    name: width
    range: [50 um, 200 um]
  - key: components.controller.parameters.level_scale
    name: q_uL_min
    range: [0.5, 8]
    scale: log
  - key: parameters.viscosity
    name: viscosity
    range: [1 mPa*s, 10 mPa*s]
    scale: log
outputs: [status, highest_strain_rate_held_per_s, position_error_rms_um, loss_reason, capture_time_s,
          D_at_hold_levels.-1.D, D_at_hold_levels.-1.D_true, D_at_hold_levels.-1.D_sigma_frame,
          D_at_hold_levels.-1.D_sigma_mean, D_at_hold_levels.-1.strain_rate]
analysis:
  held: {kind: count, where: "summary_status in ['held_to_end', 'completed_ramp']"}
  best: {kind: argmax, of: highest_strain_rate_held_per_s, where: "summary_status in ['held_to_end', 'completed_ramp']"}

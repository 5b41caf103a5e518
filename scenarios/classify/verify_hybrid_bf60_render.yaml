# cosim classify scenarios/classify/verify_hybrid_bf60_render.yaml --out results/classify/verify_hybrid_bf60_render --workers 1
# (run with n: 10 each, then resumed with n: 15: scenarios/results/classify.md section 3)
# The verification on today's main (issue 17, session 5): the design of verify_water_bf60.yaml
# (density-matched water buffer, brightfield, 40x / 0.6, bench 60 fps, sized voice-coil
# valves, the main job's LQG law, 0.5 <-> 1.0 uL/min) on the main job's hybrid master, with the
# camera in render mode (every frame rendered and analysed with the 2 px anti-alias contour,
# components/camera/image_analysis.py step 3): no noise model between the cell and the score.
name: verify_hybrid_bf60_render
description: soft vs stiff fibroblasts, density-matched water, brightfield 60 fps rendered, hybrid master
base: ../classify_device.yaml
set:
  master: {type: hybrid, step: 5 ms, tolerance: 1.0e-3}
  components.transport.parameters.settling_velocity: 0 m/s
  components.camera.parameters.fidelity: render
populations:
  - {name: soft, cell_type: fibroblast_cancerous, n: 15}
  - {name: stiff, cell_type: fibroblast_3T3, n: 15}
positive: soft
seed: 0
save_runs: true

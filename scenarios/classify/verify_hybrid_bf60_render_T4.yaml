# cosim classify scenarios/classify/verify_hybrid_bf60_render_T4.yaml --out results/classify/verify_hybrid_bf60_render_T4 --workers 1
# The verification of verify_hybrid_bf60_render.yaml (same cells: same seed and populations) with
# the modulation measured to T = 4 s (the run 2 s longer): capture 3.85 + hold 1 + T 4 + release
# 0.28 s is still inside 10 s per cell (scenarios/results/classify.md section 0).
# (run with n: 15 each, then resumed with n: 50: scenarios/results/classify.md, "Result on the merged main")
name: verify_hybrid_bf60_render_T4
description: soft vs stiff fibroblasts, density-matched water, brightfield 60 fps rendered, hybrid master, T to 4 s
base: ../classify_device.yaml
set:
  duration: 9.5 s
  master: {type: hybrid, step: 5 ms, tolerance: 1.0e-3}
  components.transport.parameters.settling_velocity: 0 m/s
  components.camera.parameters.fidelity: render
populations:
  - {name: soft, cell_type: fibroblast_cancerous, n: 50}
  - {name: stiff, cell_type: fibroblast_3T3, n: 50}
positive: soft
seed: 0
save_runs: true

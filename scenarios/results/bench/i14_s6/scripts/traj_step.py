"""Is the hybrid master's cell-trajectory gap from the transport's 5 ms communication step?
hold_and_ramp 12 s, ideal camera: the bench reference against hybrid 1e-3 at 5 ms and at 1 ms."""
from components.studies.benchmarks import HR_REFERENCE, SCEN, run, trajectory_error
base = ["duration=12 s", "components.camera.parameters.fidelity=ideal"]
_, ref, err, _ = run(SCEN / "hold_and_ramp.yaml", base + [HR_REFERENCE])
import sys
for step in (sys.argv[1:] or ["5 ms", "1 ms"]):
    w, arr, err, o = run(SCEN / "hold_and_ramp.yaml", base + ["master={type: hybrid, step: %s, tolerance: 1e-3, jit: true}" % step])
    print(step, "wall", round(w, 1), "error", err, trajectory_error(arr, ref), flush=True)

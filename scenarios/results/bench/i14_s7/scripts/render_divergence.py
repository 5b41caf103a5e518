"""Is the rendered run's trajectory gap to the reference an integration error or the camera's
sensitivity?  hold_and_ramp 12 s, the events-only default and the 2 ms co-simulated master, with
the ideal and the rendered camera: the cell-trajectory RMS between the two masters (each
against the other), and the first time their x differs by more than 1 nm.  With the rendered
camera a sub-pixel change of the cell's position can move the analysis window (and so the
noise realisation) and change a measurement; with the ideal camera it cannot."""
import json

import numpy as np

from components.studies.benchmarks import SCEN, run, trajectory_error

NEW = "master={type: hybrid, step: 50 ms, tolerance: 1e-3, jit: true}"
OLD = "master={type: hybrid, step: 2 ms, tolerance: 1e-3, jit: true, co_simulate: [transport, cell]}"
for camera in ("ideal", "render"):
    base = ["duration=12 s", f"components.camera.parameters.fidelity={camera}"]
    _, a_new, _, _ = run(SCEN / "hold_and_ramp.yaml", base + [NEW])
    _, a_old, _, _ = run(SCEN / "hold_and_ramp.yaml", base + [OLD])
    t = np.asarray(a_new["time"])
    dx = np.abs(np.asarray(a_new["transport.x"]) - np.interp(t, a_old["time"], a_old["transport.x"]))
    first = float(t[np.argmax(dx > 1e-9)]) if np.any(dx > 1e-9) else None
    print(json.dumps({"camera": camera, "new_vs_old_position_rms_um": trajectory_error(a_new, a_old)["position_rms_um"],
                      "first_time_x_differs_by_1nm_s": first, "max_dx_um": float(dx.max() * 1e6)}), flush=True)

"""How far the bench's cell-vs-reference error (components.studies.benchmarks.trajectory_error, the
main job's hybrid row against HR_REFERENCE) moves under perturbations far below the integration
error: the hybrid row at tolerance 1e-3 (1 + k 1e-9), k = 0 .. K-1 (step sizes moved by ~2.5e-10
relative, the size of the round-off the error estimate carries), camera CAMERA, the code on
PYTHONPATH.  One JSON line per run.
python error_spread.py CAMERA K"""
import json
import os
import sys

from components.studies.benchmarks import HR_REFERENCE, SCEN, realtime_variants, run, trajectory_error

camera, K = sys.argv[1], int(sys.argv[2])
cam = f"components.camera.parameters.fidelity={camera}"
_, ref, err, _o = run(SCEN / "hold_and_ramp.yaml", [cam, HR_REFERENCE])
assert not err, err
hybrid = realtime_variants()["hybrid"][0]
for k in range(K):
    tol = 1e-3 * (1 + k * 1e-9)
    master = hybrid.replace("tolerance: 1e-3", f"tolerance: {tol!r}")
    _, arr, err, o = run(SCEN / "hold_and_ramp.yaml", [cam, master])
    print(json.dumps({"code": os.environ.get("PYTHONPATH", "worktree"), "camera": camera, "tolerance": tol,
                      "solver_steps": o.stats.get("solver_steps"), "error": err, **trajectory_error(arr, ref),
                      "controller_rms_um": o.summary.get("position_error_rms_um"),
                      "capture_time_s": o.summary.get("capture_time_s")}), flush=True)

"""The tracker's quantised e on the main job's trajectory, separated from the integration error:
hold_and_ramp (13 s, ideal camera) at the 1e-6 reference tolerance with the code before and
after this branch (module swap in one process, as ab_mainjob.py), and after's default master.
Prints position RMS between the pairs (benchmarks.trajectory_error), capture, levels held.

    python quantisation_effect.py BEFORE_ROOT AFTER_ROOT
"""
import json
import os
import sys

before_root, after_root = sys.argv[1], sys.argv[2]
REF = "master={type: hybrid, step: 1 ms, tolerance: 1e-6, jit: true}"


def run(root, extra=()):
    for name in [m for m in sys.modules if m == "components" or m.startswith("components.")]:
        del sys.modules[name]
    sys.path[:] = [root] + [p for p in sys.path if p not in (before_root, after_root)]
    from components.studies.benchmarks import SCEN, run as bench_run
    _, arr, err, out = bench_run(SCEN / "hold_and_ramp.yaml", ["components.camera.parameters.fidelity=ideal", *extra])
    s = out.summary
    return arr, {"error": err, "capture_time_s": s.get("capture_time_s"), "loss_time_s": s.get("loss_time_s"),
                 "levels_completed": s.get("levels_completed"),
                 "highest_strain_rate_held_per_s": s.get("highest_strain_rate_held_per_s"),
                 "sim_wall_s": s["wall_time_s"]}


ref_before, info_rb = run(before_root, [REF])
ref_after, info_ra = run(after_root, [REF])
default_after, info_da = run(after_root)
from components.studies.benchmarks import trajectory_error  # noqa: E402  (after's module set)
print(json.dumps({"reference_before": info_rb, "reference_after": info_ra, "default_after": info_da,
                  "rms_um_reference_after_vs_reference_before": trajectory_error(ref_after, ref_before)["position_rms_um"],
                  "rms_um_default_after_vs_reference_after": trajectory_error(default_after, ref_after)["position_rms_um"],
                  "rms_um_default_after_vs_reference_before": trajectory_error(default_after, ref_before)["position_rms_um"],
                  "load": os.getloadavg()}))

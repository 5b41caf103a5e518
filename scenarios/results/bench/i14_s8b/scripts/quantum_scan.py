"""Is the quantisation's trajectory change proportional to the quantum?  hold_and_ramp (13 s,
ideal camera) at the 1e-6 reference tolerance: the before code, and the after code with the
tracker's E_QUANTUM set to each value given; position RMS of each against the before code,
and, with the default master, the controller's CPU per frame at each quantum.

    python quantum_scan.py BEFORE_ROOT AFTER_ROOT Q1 [Q2 ...]
"""
import json
import os
import sys
import time

before_root, after_root = sys.argv[1], sys.argv[2]
quanta = [float(q) for q in sys.argv[3:]]
REF = "master={type: hybrid, step: 1 ms, tolerance: 1e-6, jit: true}"


def run(root, extra=(), quantum=None):
    for name in [m for m in sys.modules if m == "components" or m.startswith("components.")]:
        del sys.modules[name]
    sys.path[:] = [root] + [p for p in sys.path if p not in (before_root, after_root)]
    from components.control.controller import TrackerController
    from components.studies.benchmarks import SCEN, run as bench_run
    if quantum is not None:
        from components.control.tracker import SaddleTracker
        SaddleTracker.E_QUANTUM = quantum
    acc = [0.0, 0]
    f = TrackerController.sample

    def timed(self, *a, **k):
        c0 = time.process_time()
        try:
            return f(self, *a, **k)
        finally:
            acc[0] += time.process_time() - c0
            acc[1] += 1
    TrackerController.sample = timed
    _, arr, err, out = bench_run(SCEN / "hold_and_ramp.yaml", ["components.camera.parameters.fidelity=ideal", *extra])
    s = out.summary
    return arr, {"error": err, "capture_time_s": s.get("capture_time_s"), "levels_completed": s.get("levels_completed"),
                 "controller_cpu_ms_per_frame": 1e3 * acc[0] / max(acc[1], 1)}


ref_before, info = run(before_root, [REF])
print(json.dumps({"run": "reference_before", **info}), flush=True)
for q in quanta:
    ref_q, info_r = run(after_root, [REF], q)
    _, info_d = run(after_root, [], q)
    from components.studies.benchmarks import trajectory_error
    print(json.dumps({"run": "after", "E_QUANTUM": q, "reference": info_r, "default_master": info_d,
                      "rms_um_reference_vs_reference_before": trajectory_error(ref_q, ref_before)["position_rms_um"],
                      "load": os.getloadavg()}), flush=True)

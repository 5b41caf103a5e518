"""The main job (hold_and_ramp, 13 s) before / after this branch's camera and controller changes,
in ONE process: the `components` package is swapped between runs (sys.modules purged, the
package root put first on sys.path), so both variants see the same machine load.

    python ab_mainjob.py BEFORE_ROOT AFTER_ROOT [REPEATS]

BEFORE_ROOT holds `components/` of the base commit (git archive f57f1d9 components | tar -x -C
BEFORE_ROOT), AFTER_ROOT the worktree.  Runs: the 1e-6 references (before code: ideal, render),
then before / after x ideal / render interleaved REPEATS times.  One JSON line per run:
simulation wall and CPU (summary wall_time_s, stats cpu_time_s), real-time factor, capture and
loss, the levels held, position RMS against the same camera mode's reference, and the wall time
per call of Camera.sample (render / noise / analysis of one frame) and TrackerController.sample
(tracker, strain-rate model, law) inside the run."""
import json
import os
import sys
import time

before_root, after_root = sys.argv[1], sys.argv[2]
repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 2
REF = "master={type: hybrid, step: 1 ms, tolerance: 1e-6, jit: true}"


def use(root):
    for name in [m for m in sys.modules if m == "components" or m.startswith("components.")]:
        del sys.modules[name]
    sys.path[:] = [root] + [p for p in sys.path if p not in (before_root, after_root)]
    import components
    assert os.path.dirname(components.__file__) == os.path.join(root, "components"), components.__file__


def timed(cls, name, acc, key):
    """Wrap cls.name to add its wall time, call count and CPU time to acc[key]."""
    f = getattr(cls, name)

    def wrapper(self, *a, **k):
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            return f(self, *a, **k)
        finally:
            acc[key][0] += time.perf_counter() - t0
            acc[key][1] += 1
            acc[key][2] += time.process_time() - c0
    setattr(cls, name, wrapper)


def run(root, fidelity, extra=()):
    """(arrays, error, outcome, per-call ms of camera.sample and controller.sample)."""
    use(root)
    from components.camera.camera import Camera
    from components.control.controller import TrackerController
    from components.studies.benchmarks import SCEN, run as bench_run
    acc = {"camera": [0.0, 0, 0.0], "controller": [0.0, 0, 0.0]}
    timed(Camera, "sample", acc, "camera")
    timed(TrackerController, "sample", acc, "controller")
    w, arr, err, out = bench_run(SCEN / "hold_and_ramp.yaml", [f"components.camera.parameters.fidelity={fidelity}", *extra])
    per = {f"{k}_ms_per_frame": 1e3 * v[0] / max(v[1], 1) for k, v in acc.items()}
    per.update({f"{k}_cpu_ms_per_frame": 1e3 * v[2] / max(v[1], 1) for k, v in acc.items()})
    per["frames"] = acc["camera"][1]
    return arr, err, out, per


refs = {}
rows = []
for fidelity in ("ideal", "render"):
    arr, err, out, per = run(before_root, fidelity, [REF])
    refs[fidelity] = arr
    s = out.summary
    print(json.dumps({"run": f"reference_1e-6_before_{fidelity}", "error": err, "sim_wall_s": s["wall_time_s"],
                      "capture_time_s": s.get("capture_time_s"), "loss_time_s": s.get("loss_time_s"),
                      "load": os.getloadavg()}), flush=True)
for rep in range(repeats):
    for fidelity in ("ideal", "render"):
        for variant, root in (("before", before_root), ("after", after_root)):
            arr, err, out, per = run(root, fidelity)
            from components.studies.benchmarks import trajectory_error
            s, st = out.summary, out.stats
            keep = {k: v for k, v in s.items() if any(w in k for w in ("capture", "loss", "held", "level", "status"))}
            row = {"run": f"{variant}_{fidelity}", "repeat": rep, "error": err, "sim_wall_s": s["wall_time_s"],
                   "sim_cpu_s": st.get("cpu_time_s"), "device_s": s["device_time_s"],
                   "realtime": s["device_time_s"] / s["wall_time_s"],
                   "realtime_cpu": s["device_time_s"] / st["cpu_time_s"] if st.get("cpu_time_s") else None,
                   "master_steps": st["steps"], "solver_steps": st.get("solver_steps"),
                   "position_rms_um_vs_ref": trajectory_error(arr, refs[fidelity])["position_rms_um"],
                   "load": os.getloadavg(), **per, **keep}
            print(json.dumps(row), flush=True)

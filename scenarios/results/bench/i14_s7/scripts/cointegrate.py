"""Transport and reduced cell co-integrated (hybrid master, events only) against the session-6
default (co-simulated at a 2 ms communication step), hold_and_ramp 12 s, ideal camera, in one
process: references first, then old/new interleaved twice.  Prints one JSON line per run."""
import json
import sys
import time

from components.studies.benchmarks import HR_REFERENCE, SCEN, run, trajectory_error

dur = sys.argv[1] if len(sys.argv) > 1 else "12 s"
camera = sys.argv[2] if len(sys.argv) > 2 else "ideal"
base = [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"]
OLD = "master={type: hybrid, step: 2 ms, tolerance: 1e-3, jit: true, co_simulate: [transport, cell]}"
NEW = "master={type: hybrid, step: 50 ms, tolerance: 1e-3, jit: true}"
REF_CO = "master={type: hybrid, step: 1 ms, tolerance: 1e-6, jit: true}"
runs = [("ref_cointegrated_1e-6", REF_CO), ("ref_s6", HR_REFERENCE.replace("}", ", co_simulate: [transport, cell]}")),
        ("old_2ms_cosim", OLD), ("new_cointegrated", NEW), ("old_2ms_cosim", OLD), ("new_cointegrated", NEW)]
refs = {}
for name, master in runs:
    c0 = time.process_time()
    w, arr, err, o = run(SCEN / "hold_and_ramp.yaml", base + [master])
    s, st = o.summary, o.stats
    row = {"run": name, "master": master.split("=", 1)[1], "error": err, "sim_wall_s": s["wall_time_s"],
           "realtime": s["device_time_s"] / s["wall_time_s"], "process_cpu_s_incl_setup": time.process_time() - c0,
           "sim_cpu_s": st.get("cpu_time_s"), "realtime_cpu": s["device_time_s"] / st["cpu_time_s"] if st.get("cpu_time_s") else None,
           "master_steps": st["steps"], "solver_steps": st.get("solver_steps"),
           "master_steps_per_device_s": st["steps"] / s["device_time_s"],
           "capture_time_s": s.get("capture_time_s"), "loss_time_s": s.get("loss_time_s")}
    for rname, ref in refs.items():
        row[f"position_rms_um_vs_{rname}"] = trajectory_error(arr, ref)["position_rms_um"]
    if name.startswith("ref"):
        refs[name] = arr
    print(json.dumps(row), flush=True)

"""Interleaved A/B of hybrid-master variants on hold_and_ramp in one process, each run's cell
trajectory against the 1e-6 reference saved by make_reference.py.
python ab_masters.py DURATION CAMERA REF.npz ROUNDS NAME=MASTER [NAME=MASTER ...]
Prints one JSON line per run."""
import json
import os
import sys
import time

import numpy as np

from components.studies.benchmarks import SCEN, run, trajectory_error

dur, camera, ref_path, rounds = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
variants = [a.split("=", 1) for a in sys.argv[5:]]
ref = dict(np.load(ref_path))
base = [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"]
for r in range(rounds):
    for name, master in variants:
        c0 = time.process_time()
        w, arr, err, o = run(SCEN / "hold_and_ramp.yaml", base + ["master=" + master])
        s, st = o.summary, o.stats
        row = {"round": r, "run": name, "master": master, "error": err, "load": os.getloadavg()[0],
               "sim_wall_s": s["wall_time_s"], "sim_cpu_s": st.get("cpu_time_s"),
               "realtime": s["device_time_s"] / s["wall_time_s"],
               "realtime_cpu": s["device_time_s"] / st["cpu_time_s"],
               "master_steps": st["steps"], "solver_steps": st.get("solver_steps"),
               "compiled_step": st.get("compiled_step"), "step_compile_s": st.get("step_compile_s"),
               "setup_and_sim_cpu_s": time.process_time() - c0, "nfev": st.get("nfev"), "njev": st.get("njev"),
               "cvodes_intervals": st.get("cvodes_intervals"), "redone_intervals": st.get("redone_intervals"),
               "capture_time_s": s.get("capture_time_s"), "loss_time_s": s.get("loss_time_s"),
               "controller_position_rms_um": s.get("position_error_rms_um")}
        if err is None:
            row.update(trajectory_error(arr, ref))
        print(json.dumps(row), flush=True)

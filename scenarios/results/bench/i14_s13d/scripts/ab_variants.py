"""Simulation CPU of the main job's variants, interleaved in one process with the order alternated
every round (A B, B A, ...: the second run of a round is ~7 % slower whichever it is, session 12):
per run the master's cpu_time_s, the summary's wall_time_s, master and solver steps, restarts.
python ab_variants.py OUT ROUNDS CAMERA NAME[:key=value,key=value] ...  (keys are full --set paths)"""
import json
import os
import sys

from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

out_path, rounds, camera = sys.argv[1], int(sys.argv[2]), sys.argv[3]
variants = []
for v in sys.argv[4:]:
    name, _, sets = v.partition(":")
    variants.append((name, [s for s in sets.split(",") if s]))
with open(out_path, "a") as fo:
    for r in range(rounds):
        for name, sets in (variants if r % 2 == 0 else variants[::-1]):
            spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"components.camera.parameters.fidelity={camera}"] + sets)
            out = run_scenario(spec, raw, progress=False, plots=False)
            st, s = out.stats, out.summary
            row = {"round": r, "variant": name, "camera": camera, "load": os.getloadavg()[0], "cpu_s": st["cpu_time_s"],
                   "wall_s": s["wall_time_s"], "realtime_wall": s["device_time_s"] / s["wall_time_s"],
                   "master_steps": st["steps"], "solver_steps": st.get("solver_steps"), "restarts": st.get("restarts"),
                   "nfev": st.get("nfev"), "capture_time_s": s.get("capture_time_s"),
                   "position_error_rms_um": s.get("position_error_rms_um")}
            fo.write(json.dumps(row) + "\n")
            fo.flush()
            print(json.dumps(row), flush=True)

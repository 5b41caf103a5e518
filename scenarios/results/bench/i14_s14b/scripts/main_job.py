"""One run of the main job (hold_and_ramp, its own 16 s unless DURATION), camera fidelity CAMERA,
camera seed SEED, further scenario overrides as extra arguments (e.g. master.tolerance=1e-2,
components.pump_main.parameters.fidelity=mean): one JSON line with the summary, simulation wall
and CPU, master and solver steps, the F and Jacobian counts and the load.  The code measured is the
one on PYTHONPATH (i14_s9b/scripts/snapshot.sh) or the installed one.
python main_job.py DURATION CAMERA SEED [OVERRIDE ...]"""
import json
import os
import sys

from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera, seed, extra = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
over = [f"components.camera.parameters.fidelity={camera}", f"components.camera.parameters.seed={seed}"] + extra
if dur != "own":
    over.insert(0, f"duration={dur}")
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", over)
load = os.getloadavg()[0]
out = run_scenario(spec, raw, progress=False, plots=False)
st = out.stats
print(json.dumps({"code": os.environ.get("PYTHONPATH", "worktree"), "camera": camera, "seed": int(seed), "overrides": extra,
                  "load": load, "sim_cpu_s": st["cpu_time_s"], "sim_wall_s": out.summary["wall_time_s"],
                  "device_time_s": out.summary["device_time_s"], "master_steps": st["steps"],
                  "solver_steps": st.get("solver_steps"), "stats": {k: v for k, v in st.items() if k not in ("samples",)},
                  "summary": {k: v for k, v in out.summary.items() if k != "wall_time_s"}}, default=str), flush=True)

"""Interleaved A/B of two code snapshots (i14_s9b/scripts/snapshot.sh folders), each run in its own
process with the snapshot first on PYTHONPATH, the order alternated every round (A B, B A, ...):
the main job's simulation CPU (the master's cpu_time_s), wall_time_s, master and solver steps and
the summary's cell keys.  python ab_processes.py OUT ROUNDS A B [--set key=value ...]"""
import json
import os
import subprocess
import sys

out_path, rounds, snaps = sys.argv[1], int(sys.argv[2]), sys.argv[3:5]
overrides = [a for a in sys.argv[5:] if a != "--set"]
CHILD = r"""
import json, os, sys
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN
import cosim
assert cosim.__file__.startswith(sys.argv[1]), cosim.__file__
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", sys.argv[2:])
out = run_scenario(spec, raw, progress=False, plots=False)
st, s = out.stats, out.summary
keys = ("capture_time_s", "levels_completed", "highest_strain_rate_held_per_s", "position_error_rms_um", "status")
print(json.dumps({"cpu_s": st["cpu_time_s"], "wall_s": s["wall_time_s"], "master_steps": st["steps"],
                  "solver_steps": st.get("solver_steps"), "camera_frames": st["samples"].get("camera"),
                  **{k: s.get(k) for k in keys}}))
"""
with open(out_path, "a") as fo:
    for r in range(rounds):
        for snap in (snaps if r % 2 == 0 else snaps[::-1]):
            env = dict(os.environ, PYTHONPATH=snap)
            res = subprocess.run([sys.executable, "-c", CHILD, snap, *overrides], env=env, capture_output=True, cwd=snap,
                                 text=True)
            if res.returncode:
                sys.exit(f"{snap}: {res.stderr[-2000:]}")
            row = {"round": r, "code": snap, "load": os.getloadavg()[0], "overrides": overrides,
                   **json.loads(res.stdout.strip().splitlines()[-1])}
            fo.write(json.dumps(row) + "\n")
            fo.flush()
            print(json.dumps(row), flush=True)

"""A/B of two code snapshots on the main job, each run in its own process, the order alternated
per round (A B, B A, ...): i14_s9b/scripts/fingerprint.py (summary, sha256 of every recorded
array, simulation wall and CPU) per run, one JSON line per run with the load.
python ab_processes.py DURATION CAMERA ROUNDS DIR_A DIR_B > OUT.jsonl  (DIRs from i14_s9b/scripts/snapshot.sh)"""
import json
import os
import subprocess
import sys
from pathlib import Path

dur, camera, rounds, a, b = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5]
script = Path(__file__).resolve().parents[2] / "i14_s9b" / "scripts" / "fingerprint.py"
env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MPLBACKEND="Agg")
for r in range(rounds):
    for code in ((a, b) if r % 2 == 0 else (b, a)):
        load = os.getloadavg()[0]
        out = subprocess.run([sys.executable, str(script), dur, camera], capture_output=True, text=True, cwd="/tmp",
                             env=dict(env, PYTHONPATH=code), check=True).stdout.strip().splitlines()[-1]
        d = json.loads(out)
        print(json.dumps({"round": r, "code": code, "load": load, "cpu_s": d["cpu_s"], "wall_s": d["wall_s"],
                          "sha256": d["sha256"], "steps": d["steps"], "solver_steps": d["solver_steps"],
                          "summary": d["summary"]}), flush=True)

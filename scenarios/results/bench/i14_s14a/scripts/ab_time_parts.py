"""Framework per event and simulation CPU of two code snapshots, each run in its own process, the
order alternated per round (A B, B A, ...): i14_s13c/scripts/time_parts.py (the main job, 16 s) per
run, one JSON line per run with the load before it.
python ab_time_parts.py CAMERA ROUNDS DIR_A DIR_B > OUT.jsonl   (DIRs from i14_s9b/scripts/snapshot.sh)"""
import json
import os
import subprocess
import sys
from pathlib import Path

camera, rounds, a, b = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
script = Path(__file__).resolve().parents[2] / "i14_s13c" / "scripts" / "time_parts.py"
env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MPLBACKEND="Agg")
for r in range(rounds):
    for code in ((a, b) if r % 2 == 0 else (b, a)):
        load = os.getloadavg()[0]
        out = subprocess.run([sys.executable, str(script), "16 s", camera, "1"], capture_output=True, text=True,
                             cwd="/tmp", env=dict(env, PYTHONPATH=code), check=True).stdout.strip().splitlines()[-1]
        d = json.loads(out)
        d.update(round=r, code=code, load_before=load)
        print(json.dumps(d), flush=True)

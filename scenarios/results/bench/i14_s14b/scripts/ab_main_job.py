"""A/B of two code snapshots (i14_s9b/scripts/snapshot.sh) on the main job, each run in its own
process (main_job.py), the order alternated per round (A B, B A, ...); one JSON line per run.
python ab_main_job.py ROUNDS CAMERA SEED DIR_A DIR_B [OVERRIDE ...] > OUT.jsonl"""
import os
import subprocess
import sys
from pathlib import Path

rounds, camera, seed, a, b, extra = int(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6:]
script = Path(__file__).resolve().parent / "main_job.py"
env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MPLBACKEND="Agg")
for r in range(rounds):
    for code in ((a, b) if r % 2 == 0 else (b, a)):
        out = subprocess.run([sys.executable, str(script), "own", camera, seed] + extra, capture_output=True, text=True,
                             cwd="/tmp", env=dict(env, PYTHONPATH=code), check=True).stdout.strip().splitlines()[-1]
        print(out.replace('{"code"', f'{{"round": {r}, "code"', 1), flush=True)

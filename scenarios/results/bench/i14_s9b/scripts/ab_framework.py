"""Interleaved A/B of the framework: the main job (hold_and_ramp, duration argv[1], camera argv[2])
run by fingerprint.py alternately with the code at A and at B (PYTHONPATH, each a `git archive`
of a commit's cosim/ components/ scenarios/), ROUNDS times: python ab_framework.py DURATION
CAMERA ROUNDS A B.
One process at a time; each run's simulation wall and CPU, master steps and the sha256 of
every recorded array.  Prints one JSON line per run, then the per-event CPU difference."""
import json
import os
import subprocess
import sys
from pathlib import Path

dur, camera, rounds, path_a, path_b = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5]
here = Path(__file__).resolve().parent
py = sys.executable
rows = []
for r in range(rounds):
    for name, env_path in (("A", path_a), ("B", path_b)):
        env = dict(os.environ, PYTHONPATH=env_path)
        out = subprocess.run([py, str(here / "fingerprint.py"), dur, camera], env=env, cwd="/tmp",
                             capture_output=True, text=True, check=True).stdout.strip().splitlines()[-1]
        row = json.loads(out)
        row = {"round": r, "run": name, "load": os.getloadavg()[0], "sha256": row["sha256"], "steps": row["steps"],
               "solver_steps": row["solver_steps"], "wall_s": row["wall_s"], "cpu_s": row["cpu_s"],
               "summary": row["summary"]}
        rows.append(row)
        print(json.dumps({k: v for k, v in row.items() if k != "summary"}), flush=True)
a = [r for r in rows if r["run"] == "A"]
b = [r for r in rows if r["run"] == "B"]
same = all(r["sha256"] == a[0]["sha256"] and r["summary"] == a[0]["summary"] for r in rows)
steps = a[0]["steps"]
da = [x["cpu_s"] for x in a]
db = [x["cpu_s"] for x in b]
print(json.dumps({"identical_arrays_and_summary": same, "steps": steps,
                  "cpu_A_s": da, "cpu_B_s": db,
                  "cpu_saved_per_event_us_pairs": [1e6 * (x - y) / steps for x, y in zip(da, db)],
                  "cpu_ratio_B_over_A_pairs": [y / x for x, y in zip(da, db)]}))

"""Whether main_job.py lines (i14_s14a/scripts/main_job.py, one JSON line per run) of a variant equal the
base's: the recorded arrays' sha256 and the summary, per camera and seed.
python same_outputs.py BASE.jsonl NEW.jsonl"""
import json
import sys

base = {(r["camera"], r["seed"]): r for r in map(json.loads, open(sys.argv[1]))}
ok = True
for line in open(sys.argv[2]):
    r = json.loads(line)
    b = base[(r["camera"], r["seed"])]
    same = r["sha256"] == b["sha256"] and r["summary"] == b["summary"] and r["steps"] == b["steps"] \
        and r["solver_steps"] == b["solver_steps"]
    ok &= same
    print(r["camera"], r["seed"], "identical" if same else "DIFFERENT", r["sha256"][:12], b["sha256"][:12])
sys.exit(0 if ok else 1)

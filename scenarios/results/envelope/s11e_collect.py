"""Collect the s11-e one_run.py records (written by the study's runner, one JSON line per run) into
scenarios/results/envelope/s11e_runs.jsonl, dropping lines that are not complete records.
Usage: python scenarios/results/envelope/s11e_collect.py RUNS_JSONL
Each record: name, e, factor, args (one_run.py overrides), load at the end, time (CPU user / sys and
wall of the run), result (run_point's record).  The runner was
    python scenarios/results/envelope/one_run.py 60 E F DIR components.controller.parameters.law=scheduled [overrides]
with the overrides of the record's args."""
import json
import sys
from pathlib import Path

out = Path(__file__).with_name("s11e_runs.jsonl")
rows = []
for line in Path(sys.argv[1]).read_text().splitlines():
    try:
        d = json.loads(line)
    except json.JSONDecodeError:
        continue
    if d.get("result", {}).get("status") != "ok":
        continue
    rows.append(d)
out.write_text("".join(json.dumps(d) + "\n" for d in rows))
print(len(rows), "runs")

"""Usage (repository root): python scenarios/results/envelope/s10_collect.py

Issue 16, session 10: the helpers' single one_run.py runs gathered into round files for
merge_rounds.py (the rule of s9_collect.py: a point is held only if its 1.0 / 0.7 / 1.3 cases all
ran and held; any lost case counts).
* s10e_1000fps_runs.jsonl: the 1000 fps runs with G following the valve gap (the runs labelled
  "G following"; the ones on the hold-gap schedule are the old code).  -> s10e_1000fps_runs.json
* s10d_row_runs.jsonl, s10d_47_runs.jsonl, s10d_50_runs.jsonl, s10d_half_runs.jsonl: the scheduled
  law (LQG below robust_above, robust law above) at 15 / 60 fps, camera seed 2 (the seed-5 repeats
  of the rows held too and are in the logs); s10d_50's first three runs ended in the order-5
  history error fixed in 94ef1d3 and are left out.  -> s10d_{15,60}fps_scheduled.json
"""
import json

from s9_collect import HERE, round_file


def runs(name, keep, skip=0):
    """(run, summary) pairs of a log whose start line satisfies keep, the first skip left out."""
    lines = [json.loads(ln.replace("NaN", "null")) for ln in (HERE / name).read_text().splitlines() if ln.strip()]
    labels, ended = [ln["run"] for ln in lines if "run" in ln], [ln for ln in lines if "run" not in ln]
    assert len(labels) == len(ended), name
    pairs = list(zip(labels, ended))[skip:]
    return [(tuple(float(v) for v in label.replace(",", " ").split()[:3]), rec) for label, rec in pairs if keep(label)]


seed2 = lambda fps: lambda label: label.startswith(f"{fps} ") and " seed 2 " in label and "law=scheduled" in label
round_file(runs("s10e_1000fps_runs.jsonl", lambda label: label.startswith("1000 ") and "G following" in label),
           "lqg", "s10e_1000fps_runs.json")
for fps, half in ((60, 22.05), (15, 6.09)):
    logs = [runs(n, seed2(fps)) for n in ("s10d_row_runs.jsonl", "s10d_47_runs.jsonl", "s10d_half_runs.jsonl")]
    logs.append(runs("s10d_50_runs.jsonl", seed2(fps), skip=3))
    round_file([r for log in logs for r in log], "scheduled", f"s10d_{fps}fps_scheduled.json", half_e=half)

"""Single envelope runs (one_run.py's JSON lines) as one round for merge_rounds.py (session 14).

A point is held when every gain case of the chosen camera seed completed its ramp.
Usage (repository root): python s14_lead_runs_to_round.py RUNS.jsonl FPS SEED COMMAND OUT.json
"""
import json
import sys

runs_path, fps, seed, command, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5]
KEYS = ["status", "highest_strain_rate_held_per_s", "position_error_rms_um", "loss_reason",
        "loss_strain_rate_per_s", "capture_time_s", "levels_completed", "strain_rate_estimate_error_rel"]
rows = [json.loads(line.replace("NaN", "null")) for line in open(runs_path)]
rows = [r for r in rows if r["seed"] == seed]
laws = {}
for law in sorted({r["law"] for r in rows}):
    points = []
    for e in sorted({r["e"] for r in rows if r["law"] == law}):
        cases = [{"gain_factor": r["factor"], **{k: r["summary"]["outputs"].get(k) for k in KEYS},
                  "run_status": r["summary"]["status"], "reason": r["summary"]["reason"]}
                 for r in rows if r["law"] == law and r["e"] == e]
        points.append({"e_per_s": e, "held": all(c["status"] == "completed_ramp" for c in cases),
                       "steps": 3, "cases": cases})
    top = max((p["e_per_s"] for p in points if p["held"]), default=None)
    laws[law] = {"e_max_per_s": top, "bracket_per_s": [top, None], "e_max_nominal_gain_per_s": None,
                 "measured_e_per_s": None, "rms_um": None, "rms_half_um": None, "points": points}
doc = {"scenario": "scenarios/hold_and_ramp.yaml", "hold_s": 5.0, "steps": 3,
       "gain_factors": [1.0, 0.7, 1.3], "camera": "render", "command": command,
       "fps": {fps: {"laws": laws}}}
with open(out, "w") as f:
    json.dump(doc, f, indent=1)

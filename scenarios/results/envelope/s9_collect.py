"""Usage (repository root): python scenarios/results/envelope/s9_collect.py

Issue 16, session 9: the single one_run.py runs of the 500 fps +-30 % row with the valve-chip e
estimate (s9e_500fps_runs.jsonl, written by the runs' shell loop: a {"run": "FPS E F"} line
when a run started, its JSON summary when it ended; the 1.0 and 1.3 runs at 189 1/s ran side
by side, so their summaries are matched to them by the order of their start, as logged) into
a round file s9e_500fps_runs.json in `cosim envelope`'s format for merge_rounds.py: one point
at 189 1/s with its three gain cases, and the RMS at half the row from the nominal run at 94.5."""
import json
from pathlib import Path

from components.control.envelope import OUTPUTS

HERE = Path("scenarios/results/envelope")
lines = [json.loads(ln.replace("NaN", "null")) for ln in (HERE / "s9e_500fps_runs.jsonl").read_text().splitlines()
         if ln.strip()]
started = [ln["run"] for ln in lines if "run" in ln]
ended = [ln for ln in lines if "run" not in ln]
assert len(started) == len(ended) == 4, (started, len(ended))
cases, half = [], None
for run, rec in zip(started, ended):
    fps, e, f = (float(v) for v in run.split())
    out = rec["outputs"]
    if e == 94.5:
        half = out["position_error_rms_um"] if out["status"] == "completed_ramp" else None
        continue
    cases.append(dict(gain_factor=f, **{k: out.get(k) for k in OUTPUTS}, run_status=rec["status"],
                      reason=rec.get("reason", "")))
cases.sort(key=lambda c: {1.0: 0, 0.7: 1, 1.3: 2}[c["gain_factor"]])
held = len(cases) == 3 and all(c["run_status"] == "ok" and c["status"] == "completed_ramp"
                               and (c["levels_completed"] or 0) >= 3 for c in cases)
entry = dict(e_max_per_s=None, bracket_per_s=[None, None], e_max_nominal_gain_per_s=None, measured_e_per_s=None,
             rms_um=None, rms_half_um=half, points=[dict(e_per_s=189.0, held=held, cases=cases)])
rnd = dict(scenario="scenarios/hold_and_ramp.yaml", hold_s=5.0, steps=3, gain_factors=[1.0, 0.7, 1.3],
           camera="render", fps={"500": dict(laws={"lqg": entry}, law="lqg")})
(HERE / "s9e_500fps_runs.json").write_text(json.dumps(rnd, indent=1) + "\n")
print("189 1/s:", "held" if held else "lost", [(c["gain_factor"], c["position_error_rms_um"]) for c in cases], "half", half)

"""Usage (repository root): python scenarios/results/envelope/s11d_collect.py

Issue 16, session 11 (s11-d): the scheduled law's single one_run.py runs at 1000 fps (camera seed 2,
5 steps: with 3 the first step of 600 1/s, 181.7 1/s, is beyond the commissioning's reach of
164 1/s) gathered into a round file for merge_rounds.py, in the shape of ``cosim envelope``'s
envelope.json: a point is held only if its 1.0 / 0.7 / 1.3 cases all ran and completed their
5 steps; the nominal run marked ``half`` at half the highest held point gives the RMS there.
s11d_row_runs.jsonl -> s11d_1000fps_scheduled_runs.json.
"""
import json
from pathlib import Path

from components.control.envelope import OUTPUTS

HERE = Path(__file__).resolve().parent
ORDER = {1.0: 0, 0.7: 1, 1.3: 2}
runs = [json.loads(ln.replace("NaN", "null")) for ln in (HERE / "s11d_row_runs.jsonl").read_text().splitlines()
        if ln.strip()]
runs = [r for r in runs if r["fps"] == 1000 and r["seed"] == 2 and r["law"] == "scheduled" and r["steps"] == 5]
points = {}
for r in runs:
    if r.get("half"):
        continue
    o = r["outputs"]
    points.setdefault(r["e"], []).append(dict(gain_factor=r["f"], **{k: o.get(k) for k in OUTPUTS},
                                              run_status=r["status"], reason=r.get("reason", "")))
pts = []
for e, cases in sorted(points.items()):
    cases.sort(key=lambda c: ORDER[c["gain_factor"]])
    held = len(cases) == 3 and all(c["run_status"] == "ok" and c["status"] == "completed_ramp"
                                   and (c["levels_completed"] or 0) >= 5 for c in cases)
    pts.append(dict(e_per_s=e, held=held, cases=cases))
top = max((p for p in pts if p["held"]), key=lambda p: p["e_per_s"])
half = next(r for r in runs if r.get("half") and r["e"] == 0.5 * top["e_per_s"])["outputs"]
lost_above = [p["e_per_s"] for p in pts if not p["held"] and p["e_per_s"] > top["e_per_s"]]
entry = dict(e_max_per_s=top["e_per_s"], bracket_per_s=[top["e_per_s"], min(lost_above, default=None)],
             e_max_nominal_gain_per_s=top["e_per_s"], measured_e_per_s=top["cases"][0]["highest_strain_rate_held_per_s"],
             rms_um=top["cases"][0]["position_error_rms_um"],
             rms_half_um=half["position_error_rms_um"] if half["status"] == "completed_ramp" else None, points=pts)
rnd = dict(scenario="scenarios/hold_and_ramp.yaml", hold_s=5.0, steps=5, gain_factors=[1.0, 0.7, 1.3], camera="render",
           fps={"1000": dict(laws={"scheduled": entry}, law="scheduled", e_max_per_s=entry["e_max_per_s"],
                             rms_um=entry["rms_um"], rms_half_um=entry["rms_half_um"])})
(HERE / "s11d_1000fps_scheduled_runs.json").write_text(json.dumps(rnd, indent=1) + "\n")
print([(p["e_per_s"], p["held"]) for p in pts], "half", entry["rms_half_um"])

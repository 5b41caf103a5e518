"""Usage (repository root): python scenarios/results/envelope/s11_lead_collect.py

Issue 16, session 11 (lead): the camera-seed-5 repeats of the two merged-main rounds' top points
(500 fps 404.588 1/s, 1000 fps 753.1 1/s with 5 steps; scheduled law, `--capture-eT 0.1`), run
one after the other by one_run.py (commands in the jsonl), gathered into a round file for
merge_rounds.py in the shape of ``cosim envelope``'s envelope.json: a point is held only if its
1.0 / 0.7 / 1.3 cases all ran and completed their steps.
s11_lead_seed5_runs.jsonl -> s11_lead_seed5_runs.json.
"""
import json
from pathlib import Path

from components.control.envelope import OUTPUTS

HERE = Path(__file__).resolve().parent
ORDER = {1.0: 0, 0.7: 1, 1.3: 2}
runs = [json.loads(ln) for ln in (HERE / "s11_lead_seed5_runs.jsonl").read_text().splitlines() if ln.strip()]
fps = {}
for fr in sorted({r["fps"] for r in runs}):
    mine = sorted((r for r in runs if r["fps"] == fr), key=lambda r: ORDER[r["f"]])
    cases = [dict(gain_factor=r["f"], **{k: r["outputs"].get(k) for k in OUTPUTS}, run_status=r["status"],
                  reason=r.get("reason", "")) for r in mine]
    held = len(cases) == 3 and all(c["run_status"] == "ok" and c["status"] == "completed_ramp"
                                   and (c["levels_completed"] or 0) >= mine[0]["steps"] for c in cases)
    point = dict(e_per_s=mine[0]["e"], held=held, cases=cases)
    entry = dict(e_max_per_s=point["e_per_s"] if held else None,
                 bracket_per_s=[point["e_per_s"], None] if held else [None, point["e_per_s"]],
                 e_max_nominal_gain_per_s=point["e_per_s"] if cases[0]["status"] == "completed_ramp" else None,
                 measured_e_per_s=cases[0]["highest_strain_rate_held_per_s"],
                 rms_um=cases[0]["position_error_rms_um"], rms_half_um=None, points=[point])
    fps[str(fr)] = dict(laws={"scheduled": entry}, law="scheduled", e_max_per_s=entry["e_max_per_s"],
                        rms_um=entry["rms_um"], rms_half_um=None)
rnd = dict(scenario="scenarios/hold_and_ramp.yaml", hold_s=5.0, steps=3, gain_factors=[1.0, 0.7, 1.3],
           camera="render", fps=fps)
(HERE / "s11_lead_seed5_runs.json").write_text(json.dumps(rnd, indent=1))
print({k: (v["e_max_per_s"], [c["status"] for c in v["laws"]["scheduled"]["points"][0]["cases"]]) for k, v in fps.items()})

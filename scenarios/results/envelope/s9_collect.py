"""Usage (repository root): python scenarios/results/envelope/s9_collect.py

Issue 16, session 9: single one_run.py runs gathered into round files in `cosim envelope`'s
format for merge_rounds.py (a point per test e with the gain cases run there, held only if
every case of 1.0 / 0.7 / 1.3 ran and held; a lost case counts for the merge wherever it ran).
The logs are JSON lines written by the runs' shell loops: {"run": "FPS E F [seed S]"} when a
run started, its summary when it ended.
* s9e_500fps_runs.jsonl (LQG, valve-chip estimate): the 1.0 and 1.3 runs at 189 1/s ran side by
  side, so their summaries are matched to them in the order of their start, as logged; the
  nominal run at 94.5 1/s is the RMS at half the row.  -> s9e_500fps_runs.json
* s9_lead_15fps_seed5_runs.jsonl, s9_lead_60fps_seed5_runs.jsonl (robust law, camera seed 5,
  run one after the other): repeats of the merged-main rounds' points.  -> s9_lead_*_seed5.json
"""
import json
from pathlib import Path

from components.control.envelope import OUTPUTS

HERE = Path("scenarios/results/envelope")
ORDER = {1.0: 0, 0.7: 1, 1.3: 2}


def read(name):
    lines = [json.loads(ln.replace("NaN", "null")) for ln in (HERE / name).read_text().splitlines() if ln.strip()]
    started = [ln["run"].split()[:3] for ln in lines if "run" in ln]
    ended = [ln for ln in lines if "run" not in ln]
    assert len(started) == len(ended), (name, len(started), len(ended))
    return [(tuple(float(v) for v in run), rec) for run, rec in zip(started, ended)]


def round_file(runs, law, out, half_e=None):
    points, half, fps_all = {}, None, set()
    for (fps, e, f), rec in runs:
        fps_all.add(fps)
        o = rec["outputs"]
        if e == half_e:
            half = o["position_error_rms_um"] if o["status"] == "completed_ramp" else None
            continue
        points.setdefault(e, []).append(dict(gain_factor=f, **{k: o.get(k) for k in OUTPUTS},
                                             run_status=rec["status"], reason=rec.get("reason", "")))
    (fps,) = fps_all
    pts = []
    for e, cases in sorted(points.items()):
        cases.sort(key=lambda c: ORDER[c["gain_factor"]])
        held = len(cases) == 3 and all(c["run_status"] == "ok" and c["status"] == "completed_ramp"
                                       and (c["levels_completed"] or 0) >= 3 for c in cases)
        pts.append(dict(e_per_s=e, held=held, cases=cases))
    entry = dict(e_max_per_s=None, bracket_per_s=[None, None], e_max_nominal_gain_per_s=None, measured_e_per_s=None,
                 rms_um=None, rms_half_um=half, points=pts)
    rnd = dict(scenario="scenarios/hold_and_ramp.yaml", hold_s=5.0, steps=3, gain_factors=[1.0, 0.7, 1.3],
               camera="render", fps={f"{fps:g}": dict(laws={law: entry}, law=law)})
    (HERE / out).write_text(json.dumps(rnd, indent=1) + "\n")
    print(out, [(p["e_per_s"], "held" if p["held"] else [(c["gain_factor"], c["status"]) for c in p["cases"]])
                for p in pts], "half", half)


if __name__ == "__main__":
    round_file(read("s9e_500fps_runs.jsonl"), "lqg", "s9e_500fps_runs.json", half_e=94.5)
    round_file(read("s9_lead_15fps_seed5_runs.jsonl"), "robust", "s9_lead_15fps_seed5.json")
    round_file(read("s9_lead_60fps_seed5_runs.jsonl"), "robust", "s9_lead_60fps_seed5.json")

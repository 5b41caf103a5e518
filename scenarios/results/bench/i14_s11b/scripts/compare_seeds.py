"""The closed-loop main job's outcome per camera seed, before / after (mainjob_seeds.sh's
summaries): capture time, status, the levels' strain rates and D, the highest level held, the
position RMS, the e estimate's error, the simulation wall time; and the before-runs' spread
over the seeds (max - min), against which the before/after difference is read.

    python compare_seeds.py OUTDIR "SEEDS" [FIDELITY [A B]] > table.md   (and OUTDIR/compare_A_B.json)

A, B: the run folders' variant names (default before, after; e.g. before before_sigma_bump).
"""
import json
import sys
from pathlib import Path

out, seeds = Path(sys.argv[1]), sys.argv[2].split()
fid = sys.argv[3] if len(sys.argv) > 3 else "render"
va, vb = sys.argv[4:6] if len(sys.argv) > 5 else ("before", "after")


def row(s):
    lv = s["D_at_hold_levels"]
    return {"capture_time_s": s["capture_time_s"], "status": s["status_reason"],
            "levels_completed": s["levels_completed"],
            "highest_strain_rate_held_per_s": s["highest_strain_rate_held_per_s"],
            "position_error_rms_um": s["position_error_rms_um"],
            "strain_rate_estimate_error_rel": s["strain_rate_estimate_error_rel"],
            **{f"level{i + 1}_e": v["strain_rate"] for i, v in enumerate(lv)},
            **{f"level{i + 1}_D": v["D"] for i, v in enumerate(lv)},
            "wall_time_s": s["wall_time_s"]}


data = {v: {seed: row(json.loads((out / f"{fid}_seed{seed}_{v}" / "summary.json").read_text())) for seed in seeds}
        for v in (va, vb)}
keys = list(data[va][seeds[0]])
print("| key | " + " | ".join(f"seed {s} {va} | seed {s} {vb}" for s in seeds) + f" | {va}: spread over seeds | largest {va}/{vb} difference |")
print("|---|" + "---|" * (2 * len(seeds) + 2))
res = {}
for k in keys:
    b = [data[va][s][k] for s in seeds]
    a = [data[vb][s][k] for s in seeds]
    num = all(isinstance(x, (int, float)) for x in b + a)
    spread = max(b) - min(b) if num else "-"
    diff = max(abs(x - y) for x, y in zip(b, a)) if num else ("same" if a == b else "differs")
    res[k] = {"before": b, "after": a, "spread_before": spread, "max_diff": diff}
    fmt = (lambda x: f"{x:.6g}") if num else str
    print(f"| {k} | " + " | ".join(f"{fmt(x)} | {fmt(y)}" for x, y in zip(b, a)) + f" | {fmt(spread) if num else spread} | {fmt(diff) if num else diff} |")
(out / f"compare_{va}_{vb}.json").write_text(json.dumps(res, indent=1))

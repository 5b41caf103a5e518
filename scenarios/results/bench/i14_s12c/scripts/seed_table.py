"""The closed-loop main job's keys at each seed, old (A) against new (B), from closed_loop_seeds.sh's
folders: capture, levels, highest level held, position RMS, e estimate error, the level means of D
and their spread over the seeds; a JSON of it.

    python seed_table.py OUTDIR OUT.json
"""
import json
import sys
from pathlib import Path

import numpy as np

root = Path(sys.argv[1])
rows = {}
for v in ("A", "B"):
    for seed in (2, 3, 5):
        s = json.loads((root / f"seed{seed}_{v}" / "summary.json").read_text())
        rows[(v, seed)] = {
            "capture_time_s": s["capture_time_s"], "levels_completed": s["levels_completed"],
            "status": s["status"], "highest_strain_rate_held_per_s": s["highest_strain_rate_held_per_s"],
            "position_error_rms_um": s["position_error_rms_um"],
            "strain_rate_estimate_error_rel": s["strain_rate_estimate_error_rel"],
            "volume_error_rel": s["volume_error_rel"], "wall_time_s": s["wall_time_s"],
            "D_levels": [lv["D"] for lv in s["D_at_hold_levels"]],
            "D_levels_se": [lv.get("D_sigma_frame", float("nan")) / np.sqrt(lv["n_frames"]) for lv in s["D_at_hold_levels"]]}
keys = ["capture_time_s", "levels_completed", "status", "highest_strain_rate_held_per_s", "position_error_rms_um",
        "strain_rate_estimate_error_rel", "volume_error_rel", "wall_time_s"]
print("| key | " + " | ".join(f"{v} seed {s}" for v in ("A", "B") for s in (2, 3, 5)) + " |")
print("|---" * 7 + "|")
for k in keys:
    vals = [rows[(v, s)][k] for v in ("A", "B") for s in (2, 3, 5)]
    print(f"| {k} | " + " | ".join(f"{x:.5g}" if isinstance(x, float) else str(x) for x in vals) + " |")
nlev = min(len(r["D_levels"]) for r in rows.values())
summary = {}
for i in range(nlev):
    a = np.array([rows[("A", s)]["D_levels"][i] for s in (2, 3, 5)])
    b = np.array([rows[("B", s)]["D_levels"][i] for s in (2, 3, 5)])
    se = np.mean([rows[(v, s)]["D_levels_se"][i] for v in ("A", "B") for s in (2, 3, 5)])
    summary[f"level_{i + 1}"] = {"A": a.tolist(), "B": b.tolist(), "A_mean": float(a.mean()), "B_mean": float(b.mean()),
                                 "A_seed_std": float(a.std(ddof=1)), "B_seed_std": float(b.std(ddof=1)),
                                 "level_mean_se": float(se)}
    print(f"| D level {i + 1} | " + " | ".join(f"{x:+.2e}" for x in list(a) + list(b)) +
          f" |  mean A {a.mean():+.2e} B {b.mean():+.2e}, seed std A {a.std(ddof=1):.1e} B {b.std(ddof=1):.1e}, "
          f"s.e. of a level mean {se:.1e}")
for k in ("position_error_rms_um", "highest_strain_rate_held_per_s"):
    a = np.array([rows[("A", s)][k] for s in (2, 3, 5)])
    b = np.array([rows[("B", s)][k] for s in (2, 3, 5)])
    summary[k] = {"A": a.tolist(), "B": b.tolist(), "A_mean": float(a.mean()), "B_mean": float(b.mean()),
                  "A_seed_std": float(a.std(ddof=1)), "B_seed_std": float(b.std(ddof=1))}
    print(f"{k}: mean A {a.mean():.5g} (std {a.std(ddof=1):.2g})  B {b.mean():.5g} (std {b.std(ddof=1):.2g})")
json.dump({"runs": {f"{v}_seed{s}": r for (v, s), r in rows.items()}, "summary": summary}, open(sys.argv[2], "w"), indent=1)

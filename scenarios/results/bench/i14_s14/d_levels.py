"""Signed D per level minus the true D in standard errors of the level mean, over the runs of a
summaries JSONL (one main-job summary per line, with D_at_hold_levels).
python d_levels.py summaries_events_seeds1-32.jsonl"""
import json
import sys

import numpy as np

runs = [json.loads(line) for line in open(sys.argv[1])]
z = np.array([[lv["D_bias"] / lv["D_sigma_mean"] for lv in r["D_at_hold_levels"]] for r in runs])
zf = np.array([[lv["D_bias"] / np.hypot(lv["D_sigma_mean"], lv["D_sigma_fixed"]) for lv in r["D_at_hold_levels"]]
               for r in runs])
print(f"{z.size} values: mean {z.mean():+.3f}, sd {z.std(ddof=1):.3f}, max |z| {abs(z).max():.2f}; "
      f"with the fixed pattern's error: mean {zf.mean():+.3f}, sd {zf.std(ddof=1):.3f}")
print("per level mean", z.mean(0).round(2), "standard error", (z.std(0, ddof=1) / len(z) ** 0.5).round(2))

"""Seed statistics of pump_study.py's output: per variant, over its camera seeds, the mean and
standard deviation of the held RMS (whole run and per level) and of the largest |D - D_true| in
standard errors per run, and the Welch t of the difference of each variant's mean RMS from the
first variant's.  python seed_spread.py DATA.jsonl"""
import json
import math
import sys
from collections import defaultdict

import numpy as np

runs = defaultdict(list)
for line in open(sys.argv[1]):
    r = json.loads(line)
    runs[r["variant"]].append(r)
first = next(iter(runs))
for name, rs in runs.items():
    rms = np.array([r["summary"]["position_error_rms_um"] for r in rs])
    top = np.array([r["levels"][-1]["x_rms_um"] for r in rs])
    dmax = [max(abs(lv.get("D_minus_true_se") or 0.0) for lv in r["levels"]) for r in rs]
    line = (f"{name}: seeds {sorted(r['seed'] for r in rs)}; RMS {rms.mean():.4f} +- {rms.std(ddof=1):.4f} um; "
            f"top level {top.mean():.4f} +- {top.std(ddof=1):.4f} um; max |D - D_true| per run {np.round(dmax, 2).tolist()} s.e.; "
            f"capture {sorted({r['summary']['capture_time_s'] for r in rs})}; highest held "
            f"{np.mean([r['summary']['highest_strain_rate_held_per_s'] for r in rs]):.4f}")
    if name != first:
        ref = np.array([r["summary"]["position_error_rms_um"] for r in runs[first]])
        t = (rms.mean() - ref.mean()) / math.sqrt(rms.var(ddof=1) / len(rms) + ref.var(ddof=1) / len(ref))
        line += f"; RMS against {first}: Welch t {t:+.2f}"
    print(line)

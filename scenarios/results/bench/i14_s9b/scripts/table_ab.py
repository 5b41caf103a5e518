"""Before/after table and bar chart from time_framework.py runs interleaved A/B (the output of
the loop in README.md): per event, each timed piece's median over the rounds, also scaled to a
common load by the solver's CPU per event (the solver does the same work in A and B: same steps,
bit-identical arrays).  python table_ab.py RUNS.txt OUT.png"""
import json
import sys
from collections import defaultdict

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

runs, cur = [], None
for line in open(sys.argv[1]):
    if line.startswith("## "):
        cur = {"code": line.split()[3], "pieces": {}}
        runs.append(cur)
    elif line.startswith("{"):
        cur.update(json.loads(line))
    elif line[:1] == " " and cur is not None:
        parts = line.split()
        if parts[-1] == "(physics)":
            parts = parts[:-1]
        if parts[1] == "other":
            cur["pieces"]["other"] = float(parts[0])
        else:
            cur["pieces"][parts[2]] = float(parts[0])
codes = list(dict.fromkeys(r["code"] for r in runs))
solver_ref = np.median([r["pieces"]["solver"] for r in runs if r["code"] == codes[0]])
by = defaultdict(lambda: defaultdict(list))
for r in runs:
    scale = solver_ref / r["pieces"]["solver"]
    by[r["code"]]["framework per event (scaled)"].append(r["framework_per_event_us"] * scale)
    by[r["code"]]["framework per event (raw)"].append(r["framework_per_event_us"])
    by[r["code"]]["sim CPU s (raw)"].append(r["sim_cpu_s"])
    for k, v in r["pieces"].items():
        by[r["code"]][k].append(v * scale)
keys = sorted({k for c in codes for k in by[c]}, key=lambda k: -np.median(by[codes[0]].get(k, [0])))
print("| per event, us (median of %d rounds, scaled by the solver) | " % len(by[codes[0]]["solver"]) + " | ".join(codes) + " |")
print("|---|" + "---|" * len(codes))
for k in keys:
    cells = [f"{np.median(by[c][k]):.1f}" if by[c].get(k) else "-" for c in codes]
    print(f"| {k} | " + " | ".join(cells) + " |")
print("loads:", {c: [round(r["load"], 1) for r in runs if r["code"] == c] for c in codes})
pieces = [k for k in keys if k not in ("solver", "controller", "indicators", "camera") and "per event" not in k
          and "CPU" not in k]
fig, ax = plt.subplots(figsize=(8, 0.35 * len(pieces) + 1.5))
y = np.arange(len(pieces))
for j, c in enumerate(codes):
    ax.barh(y + 0.4 * j, [np.median(by[c][k]) if by[c].get(k) else 0 for k in pieces], 0.4, label=c)
ax.set_yticks(y + 0.2)
ax.set_yticklabels(pieces)
ax.invert_yaxis()
ax.set_xlabel("CPU per master step (event), us, exclusive; scaled to A's solver CPU")
ax.set_title("hold_and_ramp 12 s, ideal camera: framework pieces per event")
ax.legend()
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)

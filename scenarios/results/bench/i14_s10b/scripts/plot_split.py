"""ab_per_part.png: the controller's CPU per frame by part, before / after (data/split_replay.jsonl,
alternating runs of split_replay.py), one bar per run.

    python plot_split.py
"""
import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

here = Path(__file__).resolve().parents[1]
rows = [json.loads(line) for line in (here / "data" / "split_replay.jsonl").read_text().splitlines() if line.strip()]
parts = ["e_estimate", "tracker", "law", "supervisor", "outputs"]
fig, ax = plt.subplots(figsize=(7, 4))
x = np.arange(len(parts))
runs = {"before": [], "after": []}
for r in rows:
    runs["after" if "final" in r["components"] else "before"].append(r["per_frame_ms"][0])
w = 0.8 / (len(runs["before"]) + len(runs["after"]))
k = 0
for variant, colour in (("before", "tab:grey"), ("after", "tab:blue")):
    for i, run in enumerate(runs[variant]):
        ax.bar(x + (k - 1.5) * w, [run[p] for p in parts], w, color=colour,
               label=f"{variant} (total {np.mean([r['total_ms'] for r in runs[variant]]):.2f} ms, mean)" if i == 0 else None)
        k += 1
ax.axhline(0.3, color="tab:red", ls="--", lw=1, label="issue target 0.3 ms (whole path)")
ax.set_xticks(x, ["e estimate\n(not this branch)", "tracker", "law\n(incl. predictor)", "supervisor", "outputs"])
ax.set_ylabel("CPU ms per 60 fps frame")
ax.set_title("Controller per frame, main job's 781 recorded frames (load ~8.5)")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(here / "ab_per_part.png", dpi=120)

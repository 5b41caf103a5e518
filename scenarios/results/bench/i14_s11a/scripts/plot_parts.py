"""Bar chart of the main job's CPU per master event by part, base against final (rounds of
time_parts_base_final.jsonl: i14_s10a/scripts/time_parts.py lines, then this folder's
time_framework_parts.py lines), written to parts_per_event.png beside the data.
python plot_parts.py [FOLDER]"""
import json
import sys
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

folder = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parents[1])
rows = [json.loads(line) for line in (folder / "time_parts_base_final.jsonl").read_text().splitlines() if line.strip()]
coarse = [r for r in rows if "framework" in r["per_event_us"]]
fine = [r for r in rows if "framework_us_per_event" in r]


def label(r):
    return "base" if "base" in r["code"] else "final"


fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
for ax, data, title in ((axes[0], coarse, "parts (time_parts.py)"), (axes[1], fine, "framework pieces (time_framework_parts.py)")):
    keys = sorted({k for r in data for k in r["per_event_us"]})
    if data is fine:
        keys = [k for k in keys if k.startswith("fw_") or k == "rest"]
    width = 0.8 / max(len(data), 1)
    for i, r in enumerate(data):
        vals = [r["per_event_us"].get(k, 0.0) for k in keys]
        ax.bar(np.arange(len(keys)) + i * width, vals, width,
               label=f"{label(r)} (load {r['load']:.0f})", color="tab:gray" if label(r) == "base" else "tab:blue",
               alpha=0.55 + 0.4 * (i % 2))
    ax.set_xticks(np.arange(len(keys)) + 0.4 - width / 2)
    ax.set_xticklabels([k.replace("fw_", "") for k in keys], rotation=45, ha="right")
    ax.set_ylabel("CPU per master event (us)")
    ax.set_title(f"hold_and_ramp 13 s, ideal camera: {title}")
    ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(folder / "parts_per_event.png", dpi=120)
print(folder / "parts_per_event.png")

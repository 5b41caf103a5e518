"""The s14-a A/B as a picture: simulation CPU of the main job split into solver, controller, camera
and framework (i14_s13c/scripts/time_parts.py, medians over the alternated processes), base (main)
against sample reads, ideal and rendered; and the master events per run.
python plot.py DATA_DIR  (reads tp_ideal.jsonl, tp_render.jsonl; writes ab_parts.png there)."""
import json
import statistics
import sys
from pathlib import Path

import matplotlib.pyplot as plt

folder = Path(sys.argv[1])
parts = ("solver", "controller", "camera", "framework")
fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
for ax, camera in zip(axes, ("ideal", "render")):
    rows = [json.loads(line) for line in open(folder / f"tp_{camera}.jsonl")]
    codes = sorted({r["code"] for r in rows}, key=lambda c: "new" in c)
    for i, code in enumerate(codes):
        mine = [r for r in rows if r["code"] == code]
        bottom = 0.0
        for j, part in enumerate(parts):
            cpu = statistics.median(r["per_event_us"][part] * r["master_steps"] * 1e-6 for r in mine)
            ax.bar(i, cpu, bottom=bottom, color=f"C{j}", label=part if i == 0 else None)
            bottom += cpu
        ax.text(i, bottom + 0.02, f"{mine[0]['master_steps']} events\n"
                f"{statistics.median(r['per_event_us']['framework'] for r in mine):.0f} us fw/event", ha="center", fontsize=8)
    ax.set_xticks(range(len(codes)), ["main (midpoint events)", "s14-a (sample reads)"][:len(codes)])
    ax.set_title(f"hold_and_ramp 16 s, {camera} camera")
axes[0].set_ylabel("simulation CPU [s] (median of alternated processes)")
axes[0].legend(loc="lower left", fontsize=8)
axes[0].set_ylim(0, 2.0)
fig.tight_layout()
fig.savefig(folder / "ab_parts.png", dpi=110)

"""ab_parts.png: the controller's CPU per frame by part, before and after, the median over the
interleaved replays of ab_parts.py, each replay a dot.

    python plot_parts.py [DATA_JSON OUT_PNG TARGET_MS]
    # default: ../data/ab_parts.json (s11-b: main at dba1f8f against its branch), ../ab_parts.png, 0.3
    # s12-b:   ../../i14_s12b/data/ab_parts_final.json ../../i14_s12b/ab_parts.png 0.15
"""
import sys
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

here = Path(__file__).resolve().parent
data, out, target = (Path(sys.argv[1]), Path(sys.argv[2]), float(sys.argv[3])) if len(sys.argv) > 3 else \
    (here.parent / "data" / "ab_parts.json", here.parent / "ab_parts.png", 0.3)
d = json.loads(data.read_text())
rows = d["per_frame_ms"]
parts = ["frames_1_on_ms", "e_estimate", "tracker", "law", "supervisor", "outputs"]
labels = ["whole frame\n(frames 1-780)", "e estimate", "tracker", "law", "supervisor", "outputs"]
fig, ax = plt.subplots(figsize=(8, 4.2))
x = np.arange(len(parts))
for j, (name, colour) in enumerate(zip(rows, ("tab:grey", "tab:blue"))):
    vals = np.array([[r[p] for p in parts] for r in rows[name]])
    ax.bar(x + (j - 0.5) * 0.38, np.median(vals, axis=0), 0.38, color=colour, alpha=0.6, label=f"{name} (median)")
    for v in vals:
        ax.plot(x + (j - 0.5) * 0.38, v, ".", color=colour, ms=4)
ax.set_xticks(x, labels)
ax.set_ylabel("CPU per frame [ms]")
ax.axhline(target, color="k", lw=0.8, ls="--")
ax.text(len(parts) - 0.6, target + 0.01, f"target {target:g} ms", ha="right", va="bottom", fontsize=8)
ax.set_title(f"controller per frame, main job replayed open loop, interleaved (load {d['load'][0]:.1f})", fontsize=10)
ax.legend()
fig.tight_layout()
fig.savefig(out, dpi=120)

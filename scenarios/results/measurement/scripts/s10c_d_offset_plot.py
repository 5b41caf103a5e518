"""PNG of s10c_d_offset.md: signed D minus true D per camera seed (background), at three D, with
256 and 4096 background frames.

    python s10c_d_offset_plot.py      # -> ../s10c_d_offset.png
"""
import json
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = Path(__file__).resolve().parents[1]
rows = [json.loads(line) for line in open(here / "data" / "s10c_d_offset.jsonl")]
big = [json.loads(line) for line in open(here / "data" / "s10c_d_offset_bg4096.jsonl")]
fig, ax = plt.subplots(figsize=(7, 4))
for k, (D, mk) in enumerate(((1e-4, "o"), (1e-3, "s"), (1e-2, "^"))):
    sel = [r for r in rows if r["D"] == D]
    ax.errorbar([r["seed"] + 0.1 * (k - 1) for r in sel], [1e4 * r["mean_err"] for r in sel],
                [1e4 * r["se"] for r in sel], fmt=mk, label=f"D = {D:g}, 256 background frames")
    selb = [r for r in big if r["D"] == D]
    if selb:
        ax.errorbar([r["seed"] + 0.1 * (k - 1) + 0.3 for r in selb], [1e4 * r["mean_err"] for r in selb],
                    [1e4 * r["se"] for r in selb], fmt=mk, mfc="none", label=f"D = {D:g}, 4096 frames")
ax.axhline(0, color="k", lw=0.8)
ax.set_xlabel("camera seed (fixes the background frame)")
ax.set_ylabel("signed D - true D  (1e-4)")
ax.set_title("rendered camera, held 5 um cell, 1250 frames per point")
ax.legend(fontsize=7, ncol=2)
fig.tight_layout()
fig.savefig(here / "s10c_d_offset.png", dpi=110)

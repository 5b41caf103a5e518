"""Stacked bars of frame_types.py's output: the controller's CPU per frame by the kind of frame
(median over the repeats), one bar per tree; the rest of the frame (supervisor, outputs, glue)
on top.

    python plot_frame_types.py FRAME_TYPES.json OUT.png
"""
import json
import statistics as st
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

d = json.load(open(sys.argv[1]))
names = list(d["rows"])
kinds = [k for k in d["rows"][names[0]][0] if k != "frame_ms"]
fig, ax = plt.subplots(figsize=(7.5, 4.8))
colors = plt.cm.tab10.colors
for i, name in enumerate(names):
    rs = d["rows"][name]
    bottom = 0.0
    for j, k in enumerate(kinds):
        v = st.median(r[k]["ms_per_frame"] for r in rs)
        ax.bar(i, v, bottom=bottom, color=colors[j % 10], label=k if i == 0 else None, width=0.6,
               hatch="//" if any(s in k for s in ("new", "re-centre")) else None, edgecolor="white")
        bottom += v
    rest = st.median(r["frame_ms"] for r in rs) - bottom
    ax.bar(i, rest, bottom=bottom, color="0.8", label="rest (supervisor, outputs, glue)" if i == 0 else None, width=0.6)
    ax.text(i, bottom + rest + 0.005, f"{bottom + rest:.3f} ms", ha="center")
ax.set_xticks(range(len(names)), [f"{n}\n{d['roots'][n]}" for n in names])
ax.set_ylabel("CPU per frame [ms]")
ax.set_title(f"controller frame by kind, replay of {d['frames']} frames (hatched: once per grid point)\n"
             f"load {d['load'][0]:.1f}", fontsize=10)
ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)

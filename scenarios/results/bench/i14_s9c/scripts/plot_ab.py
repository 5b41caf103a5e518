"""PNG of the before / after per-frame CPU (data/ab_replay_*.jsonl, data/ab_window_frames.json and the
cell-free rows of data/ab_camera_frame_alternating.jsonl).

    python plot_ab.py          # -> ab_per_frame.png
"""
import json
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

here = Path(__file__).resolve().parents[1]
rows = []
for line in (here / "data/ab_replay_controller.jsonl").read_text().splitlines():
    d = json.loads(line)
    rows.append((f"controller\n({d['recording'].split('_')[-1][:-4]} job)", d["cpu_ms_per_frame_before"],
                 d["cpu_ms_per_frame_after"]))
for line in (here / "data/ab_replay_camera.jsonl").read_text().splitlines()[-1:]:
    d = json.loads(line)
    rows.append(("camera\n(rendered job)", d["cpu_ms_per_frame_before"], d["cpu_ms_per_frame_after"]))
cam = {}
for line in (here / "data/ab_camera_frame_alternating.jsonl").read_text().splitlines():
    d = json.loads(line)
    if "variant" in d:
        cam[(d["variant"], d["fidelity"])] = d["cpu_ms_per_frame_blocks"]
win = json.loads((here / "data/ab_window_frames.json").read_text())
rows.append(("camera, cell\nin window", win["before_cpu_ms_blocks"], win["after_cpu_ms_blocks"]))
rows.append(("camera,\ncell-free frame", cam[("before", "render_out_of_view")], cam[("after", "render_out_of_view")]))
fig, ax = plt.subplots(figsize=(8, 4))
x = np.arange(len(rows))
for off, idx, name in ((-0.2, 1, "before"), (0.2, 2, "after")):
    vals = [np.mean(r[idx]) for r in rows]
    ax.bar(x + off, vals, 0.38, label=name)
    for xi, r in zip(x, rows):
        ax.plot([xi + off] * len(r[idx]), r[idx], "k.", ms=4)
ax.set_xticks(x, [r[0] for r in rows], fontsize=8)
ax.set_ylabel("CPU per 60 fps frame (ms)")
ax.set_title("Issue 14 (s9c): per-frame CPU, before / after, interleaved in one process\n"
             "(dots: repeats / blocks; machine load 7-9 on 2 cores)", fontsize=9)
ax.legend()
fig.tight_layout()
fig.savefig(here / "ab_per_frame.png", dpi=110)

"""PNG of the per-frame CPU before / after (data/ab_camera_frame_2.jsonl, data/ab_replay_camera.jsonl).

    python scripts/plot_ab.py      # -> ab_per_frame.png
"""
import json
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

here = Path(__file__).resolve().parents[1]
synth = [json.loads(line) for line in open(here / "data" / "ab_camera_frame_2.jsonl")]
replay = json.loads(open(here / "data" / "ab_replay_camera.jsonl").readline())
cases = {"synthetic, cell in window": "render", "synthetic, cell-free": "render_out_of_view", "synthetic, ideal": "ideal"}
labels, before, after = [], [], []
for name, fid in cases.items():
    row = {r["variant"]: r for r in synth if r.get("fidelity") == fid and "variant" in r}
    labels.append(name)
    before.append(row["before"]["cpu_ms_per_frame_blocks"])
    after.append(row["after"]["cpu_ms_per_frame_blocks"])
labels.append("main job's 781 frames, replayed")
before.append(replay["cpu_ms_per_frame_before"])
after.append(replay["cpu_ms_per_frame_after"])
x = np.arange(len(labels))
fig, ax = plt.subplots(figsize=(8, 4))
for off, vals, name in ((-0.18, before, "before (72b6724)"), (0.18, after, "after")):
    ax.bar(x + off, [np.median(v) for v in vals], 0.34, label=name)
    for xi, v in zip(x + off, vals):
        ax.plot([xi] * len(v), v, "k.", ms=3)
ax.set_xticks(x, labels, fontsize=8)
ax.set_ylabel("CPU ms per frame (blocks; load 7-9)")
ax.set_title("rendered camera per 60 fps frame, interleaved in one process")
ax.legend()
fig.tight_layout()
fig.savefig(here / "ab_per_frame.png", dpi=110)

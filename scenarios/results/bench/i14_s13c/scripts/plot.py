"""The PNGs of this folder from its data: the simulation CPU per event split into its parts (base
against final, time_parts.py runs of parts_*.jsonl, alternated) and the whole-run CPU of the A/B
rounds (ab_*.jsonl, processes alternated).  python plot.py DATA_DIR OUT_DIR BASE_CODE FINAL_CODE"""
import json
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

data, out, base, final = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3], sys.argv[4]


def rows(name):
    return [json.loads(line) for line in (data / name).read_text().splitlines() if line.strip()]


parts = [r for r in rows("parts_final_quiet.jsonl") if "per_frame_ms" in r]
keys = ["framework", "solver", "controller", "camera", "indicators"]
fig, ax = plt.subplots(figsize=(7, 4))
for j, code in enumerate((base, final)):
    runs = [r for r in parts if r["code"] == code]
    bottom = 0.0
    for k, key in enumerate(keys):
        v = np.mean([r["per_event_us"].get(key, 0.0) for r in runs])
        ax.bar(j, v, bottom=bottom, color=f"C{k}", label=key if j == 0 else None)
        ax.text(j, bottom + v / 2, f"{v:.0f}", ha="center", va="center", fontsize=8)
        bottom += v
ax.set_xticks([0, 1], ["base (06dba48)", "final (54f26dd)"])
ax.set_ylabel("CPU per master event [us]")
ax.set_title(f"hold_and_ramp 16 s, ideal camera: 1699 events, mean of {len(parts) // 2} runs each")
ax.legend(fontsize=8, loc="upper right")
fig.tight_layout()
fig.savefig(out / "parts_per_event.png", dpi=120)

fig, axs = plt.subplots(1, 2, figsize=(9, 3.5))
for ax, camera in zip(axs, ("ideal", "render")):
    ab = rows(f"ab_{camera}_final_quiet.jsonl")
    for j, code in enumerate((base, final)):
        cpu = [r["cpu_s"] for r in ab if r["code"] == code]
        ax.plot(np.full(len(cpu), j) + np.linspace(-0.1, 0.1, len(cpu)), cpu, "o", color=f"C{j}")
    ax.set_xticks([0, 1], ["base", "final"])
    ax.set_xlim(-0.5, 1.5)
    ax.set_ylabel("simulation CPU [s]")
    ax.set_title(f"{camera} camera, processes alternated")
fig.tight_layout()
fig.savefig(out / "ab_cpu.png", dpi=120)

"""The controller's CPU per frame by part (replay, ab_replay.py's JSON) and the main job's
simulation CPU per run (ab_alternated.py's JSON lines), base against final, as one PNG.

    python plot_ab.py AB_REPLAY.json AB_MAINJOB.jsonl BASE_ROOT FINAL_ROOT OUT.png
"""
import json
import statistics as st
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

replay = json.load(open(sys.argv[1]))
runs = [json.loads(line) for line in open(sys.argv[2]) if line.strip()]
base, final, out = sys.argv[3], sys.argv[4], sys.argv[5]

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
parts = ["tracker_ms_per_frame", "law_ms_per_frame", "e estimate_ms_per_frame"]
names = list(replay["rows"])
width = 0.8 / len(names)
for j, name in enumerate(names):
    rows = replay["rows"][name]
    rest = [r["frame_ms"] - sum(r[p] for p in parts) for r in rows]
    cols = [[r[p] for r in rows] for p in parts] + [rest, [r["frame_ms"] for r in rows]]
    med = [1e3 * st.median(c) for c in cols]
    err = [[m - 1e3 * min(c) for m, c in zip(med, cols)], [1e3 * max(c) - m for m, c in zip(med, cols)]]
    ax1.bar([i + j * width for i in range(len(cols))], med, width, yerr=err, capsize=3, label=name)
ax1.set_xticks([i + 0.4 - width / 2 for i in range(5)])
ax1.set_xticklabels(["tracker", "law", "e estimate", "rest", "whole frame"])
ax1.set_ylabel("CPU per frame [us] (median, min-max)")
ax1.set_title(f"controller replay, {replay['frames']} frames, {len(replay['rows'][names[0]])} alternated")
ax1.legend()

keys = sorted({(r["camera"], r["seed"]) for r in runs})
for j, (root, label) in enumerate(((base, "base"), (final, "final"))):
    for i, k in enumerate(keys):
        cpu = [r["cpu_s"] for r in runs if r["code"] == root and (r["camera"], r["seed"]) == k]
        ax2.plot([i + (j - 0.5) * 0.2] * len(cpu), cpu, "o", color=f"C{j}", label=label if i == 0 else None)
ax2.set_xticks(range(len(keys)))
ax2.set_xticklabels([f"{c}\nseed {s}" for c, s in keys])
ax2.set_ylabel("simulation CPU per run [s]")
ax2.set_title("main job, 16 s, one run per process, order alternated")
ax2.legend()
fig.tight_layout()
fig.savefig(out, dpi=110)

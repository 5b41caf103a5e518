"""Bar chart of the controller frame's split (split_compiled.py lines, median per root) and of
the DARE's CPU per solve (dare_ab.py), base against this branch.

    python plot_split.py SPLIT.jsonl DARE_AB.json OUT.png
"""
import json
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

rows = [json.loads(line) for line in open(sys.argv[1])]
roots = sorted({r["root"] for r in rows})
pieces = list(rows[0]["ms_per_frame"])
med = {root: [1e3 * statistics.median([r["ms_per_frame"][p] for r in rows if r["root"] == root]) for p in pieces]
       for root in roots}
dare = json.load(open(sys.argv[2]))

fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 5.5), gridspec_kw={"width_ratios": [3, 1]})
y = range(len(pieces))
for i, root in enumerate(roots):
    ax.barh([v + 0.4 * i for v in y], med[root], height=0.4, label=root)
ax.set_yticks([v + 0.2 for v in y], [p.strip() for p in pieces], fontsize=8)
ax.invert_yaxis()
ax.set_xlabel("CPU per frame [us] (median of the replays; nested pieces include their children)")
ax.set_title("controller frame, main job replay (781 frames)")
ax.legend(fontsize=8)
names = list(dare["cpu_ms_per_solve"])
bx.boxplot([[1e3 * v for v in dare["cpu_ms_per_solve"][k]] for k in names], tick_labels=names)
bx.set_ylabel("CPU per DARE solve [us]")
bx.set_title(f"{dare['problems']} main-job DAREs, bitwise equal: {dare['bitwise_equal']}", fontsize=9)
bx.set_ylim(bottom=0)
fig.tight_layout()
fig.savefig(sys.argv[3], dpi=110)

"""data/ab_parts.png: framework per event of every run of the A/Bs (base and cN, ideal and rendered, in run
order) and the Python calls per event after each step.  python plot.py DATA_DIR"""
import json
import sys
from pathlib import Path

import matplotlib.pyplot as plt

data = Path(sys.argv[1])
fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
for k, step in enumerate(("c2", "c3", "c4")):
    for camera, marker in (("ideal", "o"), ("render", "s")):
        path = data / f"tp_{step}_{camera}.jsonl"
        runs = [json.loads(line) for line in open(path)]
        for r in runs:
            base = r["code"].endswith("base")
            x = 3 * k + (0 if base else 1) + (0.15 if camera == "render" else 0)
            ax.plot(x, r["per_event_us"]["framework"], marker, color="tab:gray" if base else "tab:blue",
                    mfc="none" if camera == "render" else None)
ax.set_xticks([0, 1, 3, 4, 6, 7], ["base", "c2", "base", "c3", "base", "c4"])
ax.set_ylabel("framework per master event [us]")
ax.set_title("alternated runs, own process each (o ideal, open square rendered)")
names = ["base", "c1", "c2", "c3", "c4"]
calls = [json.load(open(data / f"calls_{n}.json"))["python_calls_per_event"] for n in names]
bx.bar(names, calls, color=["tab:gray"] + ["tab:blue"] * 4)
for i, c in enumerate(calls):
    bx.text(i, c + 0.3, f"{c:.2f}", ha="center")
bx.set_ylabel("Python calls of cosim/ per master event")
bx.set_title("calls per event (load-independent)")
fig.tight_layout()
fig.savefig(data / "ab_parts.png", dpi=120)

"""The plot of this folder's measurements: framework per event and simulation CPU per run (base and this
branch, ideal and rendered camera, from data/tp_*.jsonl of ab_time_parts.py) and Python calls per event
(data/calls_*.json of calls_per_event.py).  python plot.py DATA_DIR  ->  DATA_DIR/ab_parts.png"""
import json
import sys
from pathlib import Path

import matplotlib.pyplot as plt

data = Path(sys.argv[1])
fig, axes = plt.subplots(1, 3, figsize=(13, 4))
for camera, marker in (("ideal", "o"), ("render", "s")):
    path = data / f"tp_final_{camera}.jsonl"
    if not path.exists():
        continue
    for line in path.read_text().splitlines():
        d = json.loads(line)
        x = 0 if "base" in d["code"] else 1
        colour = "tab:grey" if x == 0 else "tab:blue"
        axes[0].plot(x + (0.1 if camera == "render" else -0.1), d["per_event_us"]["framework"], marker, color=colour)
        axes[1].plot(x + (0.1 if camera == "render" else -0.1), d["sim_cpu_s"], marker, color=colour)
for ax, label in ((axes[0], "framework per event [us]"), (axes[1], "simulation CPU [s]")):
    ax.set_xticks([0, 1], ["base 73ec14b", "s14-d"])
    ax.set_ylabel(label)
    ax.set_title(f"{label.split(' [')[0]} (o ideal, s rendered)")
axes[0].axhline(50, color="tab:red", ls="--", lw=1)
axes[0].text(0.5, 52, "issue 14: <= 50 us", color="tab:red", ha="center")
names, py, c = [], [], []
for name in ("base", "c1", "c3", "final"):
    path = data / f"calls_{name}.json"
    if path.exists():
        d = json.loads(path.read_text())
        names.append(name)
        py.append(d["python_calls_per_event"])
        c.append(d["c_calls_per_event"])
xs = range(len(names))
axes[2].bar([x - 0.2 for x in xs], py, 0.4, label="Python calls (cosim/)")
axes[2].bar([x + 0.2 for x in xs], c, 0.4, label="calls into C from cosim/")
axes[2].set_xticks(list(xs), names)
axes[2].set_ylabel("calls per master event")
axes[2].set_title("calls per event (load-independent)")
axes[2].legend(fontsize=8)
fig.tight_layout()
fig.savefig(data / "ab_parts.png", dpi=110)

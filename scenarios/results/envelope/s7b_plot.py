"""Usage (repository root): python scenarios/results/envelope/s7b_plot.py

Issue 16 part B: s7b_highfps.png from s7b_runs.json.  Left: the 1000 fps nominal run to
600 1/s against the master's communication interval (the DAC bounds the 2 ms master's to
1 ms): the level held (measured e) or the chip's e at the loss.  Right: every 0.25 ms run at
500 / 1000 fps, test level against frame rate, by gain case, held (filled) or lost (open, at
the loss e)."""
import json
import re
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

HERE = Path(__file__).resolve().parent
runs = json.loads((HERE / "s7b_runs.json").read_text())


def reached(r):
    o = r["outputs"]
    return (o["highest_strain_rate_held_per_s"], True) if o["status"] == "completed_ramp" else \
        (o["loss_strain_rate_per_s"], False)


fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
for name, h in (("base1000", 1.0), ("step05_1000", 0.5), ("step025_1000", 0.25), ("step01_1000", 0.1)):
    e, held = reached(runs[name])
    a.plot(h, e, "o" if held else "x", color="C2" if held else "C3", ms=9)
a.axhline(600, ls="--", color="k", lw=0.8, label="target 600 1/s")
a.set_xscale("log")
a.set_xlabel("communication interval [ms] (2 ms master = 1 ms: the DAC)")
a.set_ylabel("e held (o) / lost at (x) [1/s]")
a.set_title("1000 fps, nominal gain, test level 600 1/s")
a.legend()
colors = {"0.7": "C0", "1.0": "C1", "1.3": "C2"}
for name, r in runs.items():
    m = re.search(r"one_run.py (\d+) ([\d.]+) ([\d.]+) ", r["command"])
    if "0.25 ms" not in r["command"] or "--steps 1 " in r["command"] or m.group(3) not in colors:
        continue
    fps, e_test, f = float(m.group(1)), float(m.group(2)), m.group(3)
    e, held = reached(r)
    x = fps * {"0.7": 0.93, "1.0": 1.0, "1.3": 1.07}[f]
    b.plot(x, e_test if held else e, "o", color=colors[f], mfc=colors[f] if held else "none", ms=8)
for f, c in colors.items():
    b.plot([], [], "o", color=c, label=f"true/model gain {f}")
b.plot([500, 1000], [350, 600], "k_", ms=30, label="targets")
b.set_xscale("log")
b.set_xlabel("frame rate [fps] (cases offset)")
b.set_ylabel("test level held (filled) / lost at (open) [1/s]")
b.set_title("master 0.25 ms: the gain cases")
b.legend(fontsize=8)
fig.tight_layout()
fig.savefig(HERE / "s7b_highfps.png", dpi=110)
print("wrote", HERE / "s7b_highfps.png")

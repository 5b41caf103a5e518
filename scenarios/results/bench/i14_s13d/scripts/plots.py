"""The PNGs of scenarios/results/bench/i14_s13d/README.md from its data files:
cost_per_level.png (event_cost.py's ideal and rendered runs: CPU per device second by part and
level, solver steps and rejected attempts per level), pump_variants.png (pump_study.py: held RMS and
strain-rate ripple per level over the camera seeds; ab_variants.py: simulation CPU per variant).
python plots.py (from the worktree root)"""
import collections
import json
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

D = Path("scenarios/results/bench/i14_s13d/data")


def load(name):
    lines = [json.loads(x) for x in (D / name).read_text().splitlines()]
    return lines[0], lines[1:]


fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
parts = ("solver", "camera", "controller", "framework")
for k, cam in enumerate(("ideal", "render")):
    _, rows = load(f"ec_{cam}_1.jsonl")
    per = collections.defaultdict(collections.Counter)
    for r in rows:
        lv = int(r["level"])
        per[lv]["dt"] += r["h"]
        for p in parts + ("steps", "rejected"):
            per[lv][p] += r[p]
        if "microstep" in r["kind"]:
            per[lv]["micro_steps"] += r["steps"]
    lv = sorted(per)
    bottom = np.zeros(len(lv))
    x = np.arange(len(lv)) + (k - 0.5) * 0.38
    for p, c in zip(parts, ("C0", "C1", "C2", "C7")):
        v = np.array([1e3 * per[i][p] / per[i]["dt"] for i in lv])
        axes[0].bar(x, v, 0.36, bottom=bottom, color=c, label=p if k == 0 else None,
                    hatch="//" if cam == "render" else None, edgecolor="k", lw=0.3)
        bottom += v
    mk = "o" if cam == "ideal" else "s"
    axes[1].plot(lv, [per[i]["steps"] / per[i]["dt"] for i in lv], mk + "-", label=f"{cam}: accepted")
    axes[1].plot(lv, [per[i]["rejected"] / per[i]["dt"] for i in lv], mk + "--", label=f"{cam}: rejected")
    axes[1].plot(lv, [per[i]["micro_steps"] / per[i]["dt"] for i in lv], mk + ":", label=f"{cam}: after a micro-step")
axes[0].set(xlabel="level (0: fill, capture and first hold)", ylabel="CPU ms per device second",
            title="ideal (plain) and rendered (hatched) camera")
axes[0].legend(fontsize=8)
axes[1].set(xlabel="level", ylabel="solver steps per device second", title="RODAS4 steps")
axes[1].legend(fontsize=7)
ab = [json.loads(x) for f in ("ab_pump_render.jsonl", "ab_pump_ideal.jsonl") for x in (D / f).read_text().splitlines()]
for j, cam in enumerate(("ideal", "render")):
    for i, var in enumerate(("pulse", "mean")):
        v = [r["cpu_s"] for r in ab if r["camera"] == cam and r["variant"] == var]
        axes[2].plot(np.full(len(v), 2 * j + i), v, "o", color="C0" if var == "pulse" else "C3")
axes[2].set_xticks(range(4), ["ideal\npulse", "ideal\nmean", "render\npulse", "render\nmean"])
axes[2].set(ylabel="simulation CPU [s] (16 s of device time)", title="pumps: pulse vs mean fidelity (interleaved)")
fig.tight_layout()
fig.savefig(D.parent / "cost_per_level.png", dpi=110)

rows = [json.loads(x) for x in (D / "pump_study.jsonl").read_text().splitlines()]
rows += [r for r in map(json.loads, (D / "pump_study_c2.jsonl").read_text().splitlines()) if r["variant"] == "phase05"]
fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
colors = {"pulse": "C0", "mean": "C3", "f1500": "C2", "phase05": "C4"}
for r in rows:
    lv = [l["level"] for l in r["levels"]]
    off = {"pulse": -0.2, "mean": 0.0, "f1500": 0.2, "phase05": -0.1}[r["variant"]]
    lab = {"pulse": "pulse 150 Hz", "mean": "mean", "f1500": "pulse 1500 Hz",
           "phase05": "pulse, step_phase 1/2"}[r["variant"]] if r["seed"] == 2 else None
    axes[0].plot(np.array(lv) + off, [l["x_rms_um"] for l in r["levels"]], "o", color=colors[r["variant"]], label=lab)
    axes[1].plot(np.array(lv) + off, [l["e_std"] for l in r["levels"]], "o", color=colors[r["variant"]], label=lab)
axes[0].set(xlabel="level", ylabel="RMS of the true x while held [um]", title="held RMS per level, camera seeds 2 / 3 / 5")
axes[1].set(xlabel="level", ylabel="std of chip.strain_rate, level's last half [1/s]", title="strain-rate ripple")
for a in axes:
    a.legend(fontsize=8)
fig.tight_layout()
fig.savefig(D.parent / "pump_variants.png", dpi=110)

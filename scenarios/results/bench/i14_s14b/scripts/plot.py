"""PNG plots of this folder's data: floor.png (solver steps and the solver's floor CPU per fidelity
variant, at 1e-3 and 1e-2, before and after, from data/floor.jsonl) and step.png (one warm RODAS4
step's pieces after, timed in C, data/micro_step.jsonl, beside the whole step before and after,
data/micro_solver.jsonl).
python plot.py"""
import json
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt    # noqa: E402
import numpy as np    # noqa: E402

here = Path(__file__).resolve().parents[1]
data = here / "data"
rows = [json.loads(line) for line in open(data / "floor.jsonl")]
variants = ["base", "tol_1e-2", "pumps_mean", "dac_continuous", "camera_frame_start", "all_three"]
labels = ["main job\n(pulse pumps,\nDAC 1 kHz,\nmidpoint)", "run at\ntol 1e-2", "pumps\nmean", "DAC\ncontinuous",
          "camera\nframe start", "all three"]
best = defaultdict(dict)      # (code, variant) -> the minimum floor CPU over rounds per tolerance
for r in rows:
    code = "before" if r["code"].endswith("base") else "after"
    for tol in ("0.001", "0.01"):
        f = r.get(f"floor_{tol}")
        if f is None:
            continue
        key = (code, r["variant"], tol)
        if key not in best or f["solver_cpu_s"] < best[key]["solver_cpu_s"]:
            best[key] = dict(f, sim_cpu_s=r["sim_cpu_s"], master_steps=r["master_steps"])
fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 4.8))
x = np.arange(len(variants))
w = 0.2
for k, (code, tol, c) in enumerate([("after", "0.001", "C0"), ("after", "0.01", "C1")]):
    steps = [best.get((code, v, tol) if not (v == "tol_1e-2" and tol == "0.001") else None, {}).get("steps", np.nan)
             for v in variants]
    a1.bar(x + (k - 0.5) * w * 2, steps, 2 * w, color=c, label=f"replayed at tolerance {float(tol):g}")
a1.set_xticks(x, labels, fontsize=8)
a1.set_ylabel("solver steps (16 s of device time)")
a1.set_title("RODAS4 steps per fidelity choice (one change each)")
a1.legend(fontsize=8)
for k, (code, tol, c, hatch) in enumerate([("before", "0.001", "0.6", ""), ("after", "0.001", "C0", ""),
                                           ("before", "0.01", "0.8", "//"), ("after", "0.01", "C1", "//")]):
    cpu = [best.get((code, v, tol), {}).get("solver_cpu_s", np.nan) for v in variants]
    a2.bar(x + (k - 1.5) * w, cpu, w, color=c, hatch=hatch, label=f"{code}, tolerance {float(tol):g}")
a2.axhline(0.16, color="k", ls="--", lw=1)
a2.text(len(variants) - 0.5, 0.165, "100x real time: 0.16 s for everything", ha="right", fontsize=8)
a2.set_xticks(x, labels, fontsize=8)
a2.set_ylabel("solver CPU alone [s] (replayed, no framework)")
a2.set_title("The solver's floor on the main job")
a2.legend(fontsize=8)
fig.tight_layout()
fig.savefig(here / "floor.png", dpi=120)

ms = [json.loads(line) for line in open(data / "micro_step.jsonl")]
mv = [json.loads(line) for line in open(data / "micro_solver.jsonl")]
pieces = defaultdict(list)
for m in ms:
    for k, v in m["ns_per_call"].items():
        pieces[k].append(v / 1000)
step = {k: np.median(v) for k, v in pieces.items()}
split = [("6 F", 6 * step["F"]), ("J (sparse)", step["J (sparse)"]), ("W + block LU", step["block LU (with assembly)"]),
         ("6 solves", 6 * step["one solve"])]
rest = step["rodas_step (h 0.1 ms)"] - sum(v for _k, v in split)
split.append(("stage sums, norm, control", rest))
whole = defaultdict(list)
for m in mv:
    whole["before" if m["code"].endswith("base") else "after"].append(m["us_per_call"]["rodas_step (h 0.1 ms, no rejection)"])
fig, ax = plt.subplots(figsize=(8, 3.6))
left = 0.0
for k, (name, v) in enumerate(split):
    ax.barh(0, v, left=left, color=f"C{k}", label=f"{name} {v:.2f} us")
    left += v
ax.barh(1, np.median(whole["after"]), color="0.5")
ax.barh(2, np.median(whole["before"]), color="0.3")
ax.set_yticks([0, 1, 2], ["after, in C", "after (ctypes call)", "before (ctypes call)"])
for yv, v in ((1, np.median(whole["after"])), (2, np.median(whole["before"]))):
    ax.text(v + 0.3, yv, f"{v:.1f} us", va="center", fontsize=8)
ax.set_xlabel("one warm RODAS4 step of the main job's 45-state block [us]")
ax.legend(fontsize=7, loc="lower right")
fig.tight_layout()
fig.savefig(here / "step.png", dpi=120)
print("wrote floor.png, step.png")

"""Tables of scenarios/results/measurement/s10c_d_offset.md from the jsonl files of
s10c_d_offset.py (and the main job's summary.json, if given).

    python s10c_d_offset_table.py [MAIN_JOB_SUMMARY.json ...]
"""
import json
import sys
from pathlib import Path

import numpy as np

data = Path(__file__).resolve().parents[1] / "data"


def rows(name):
    return [json.loads(line) for line in open(data / name)]


centre = rows("s10c_d_offset.jsonl")
print("| camera seed | D = 1e-4 | D = 1e-3 | D = 1e-2 |\n|---|---|---|---|")
for seed in sorted({r["seed"] for r in centre}):
    print(f"| {seed} | " + " | ".join(f"{r['mean_err']:+.2e} +- {r['se']:.1e}" for r in centre if r["seed"] == seed) + " |")
for D in sorted({r["D"] for r in centre}):
    m = np.array([r["mean_err"] for r in centre if r["D"] == D])
    print(f"D {D:g}: mean over {m.size} seeds {m.mean():+.2e} +- {m.std(ddof=1) / np.sqrt(m.size):.1e} (s.e.), "
          f"sd over seeds {m.std(ddof=1):.1e}")
big = rows("s10c_d_offset_bg4096.jsonl")
print("\n| seed | D | 256 background frames | 4096 background frames |\n|---|---|---|---|")
for r in big:
    r256 = next(c for c in centre if c["seed"] == r["seed"] and c["D"] == r["D"])
    print(f"| {r['seed']} | {r['D']:g} | {r256['mean_err']:+.2e} +- {r256['se']:.1e} | {r['mean_err']:+.2e} +- {r['se']:.1e} |")
for n, sel in ((256, [next(c for c in centre if c["seed"] == r["seed"] and c["D"] == r["D"]) for r in big]), (4096, big)):
    m = np.array([r["mean_err"] for r in sel])
    se = np.array([r["se"] for r in sel])
    print(f"{n} frames: rms offset over these {m.size} (seed, D) {np.sqrt(np.mean(m ** 2)):.1e}; "
          f"excess over the frames' noise sqrt(rms^2 - se^2) {np.sqrt(max(np.mean(m ** 2) - np.mean(se ** 2), 0)):.1e}")
pos = rows("s10c_d_offset_mainjob_position.jsonl")
print("\nmain job's position:", [(r["bg_frames"], f"{r['mean_err']:+.2e} +- {r['se']:.1e}") for r in pos])
for path in sys.argv[1:]:
    s = json.load(open(path))
    lv = s["D_at_hold_levels"]
    z = [(v["D"] - v["D_true"]) / v["D_sigma_mean"] for v in lv]
    print(f"\n{path}: D - D_true per level", " ".join(f"{v['D'] - v['D_true']:+.2e}" for v in lv),
          "| in s.e. of the level mean", " ".join(f"{x:+.2f}" for x in z),
          f"| mean {np.mean([v['D'] - v['D_true'] for v in lv]):+.2e}, D_sigma_fixed",
          " ".join(f"{v['D_sigma_fixed']:.1e}" for v in lv))

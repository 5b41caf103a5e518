"""Plots of the s11-e study (issue 16): the centre noise against its bound, the 50 1/s runs, a loss.

Reads scenarios/results/measurement/s11e_centre_noise.jsonl (s11e_centre_noise.py),
scenarios/results/envelope/s11e_runs.jsonl (one_run.py records, collected from the run folders) and,
for the trace panels, the run folders' results.h5 given on the command line: the 50.0 1/s 1.0 case
(contour_50_10_s2, bright16_50_10_s5) and the 47.0 1/s 1.3 case (bright16_47_13_s2, short_47_13_s2).  Writes s11e_study.png
beside this file.
Usage (repository root): python scenarios/results/envelope/s11e_plot.py RUN_50_A RUN_50_B RUN_47_A RUN_47_B
"""
import json
import sys
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from cosim.results import load_results

here = Path(__file__).parent
noise = [json.loads(l) for l in (here.parent / "measurement" / "s11e_centre_noise.jsonl").read_text().splitlines()]
runs = [json.loads(l) for l in (here / "s11e_runs.jsonl").read_text().splitlines()]
fig, ax = plt.subplots(2, 2, figsize=(15, 10))
ax = ax.ravel()

a = ax[0]
labels = [f"{r['contrast'][:5]}\nR {r['R_um']:g} D {r['D']:g}" for r in noise]
xs = np.arange(len(noise))
for off, key, lab in ((-0.27, "crb", "Cramer-Rao bound (8-bit ADC)"), (-0.09, "crb_noadc", "bound without the ADC"),
                      (0.09, "sigma_c", "contour (camera default)"), (0.27, "sigma_f", "least-squares fit (centre_fit)")):
    a.bar(xs + off, [0.5 * (r[f"{key}x_nm" if key.startswith("sigma") else f"{key}_x_nm"]
                            + r[f"{key}y_nm" if key.startswith("sigma") else f"{key}_y_nm"]) for r in noise], 0.18, label=lab)
a.set_xticks(xs, labels, fontsize=7)
a.set_yscale("log")
a.set_ylabel("per-frame centre error, per axis (nm)")
a.set_title("60 fps camera (40x / 0.6, 2 ms), still cell")
a.legend(fontsize=7)

a = ax[1]
configs = {}
for r in runs:
    if abs(r["e"] - 50.0) > 1e-9:
        continue
    cfg = r["name"].rsplit("_", 3)[0]
    cfg = "fit" if cfg.startswith("fit") else cfg      # fit, fit2, fit3: the same estimator (s11e md)
    configs.setdefault(cfg, []).append(r)
names = sorted(configs)
for i, cfg in enumerate(names):
    for r in configs[cfg]:
        o = r["result"]["outputs"]
        held = o["status"] == "completed_ramp"
        seed = 5 if "seed=5" in r["args"] else 2
        a.scatter(r["factor"] + (0.02 if seed == 5 else -0.02), i, marker="o" if held else "x", s=60,
                  color="g" if held else "r")
        a.annotate(f"s{seed}: " + (f"{o['position_error_rms_um']:.2f} um" if held else f"lost {o['loss_strain_rate_per_s']:.1f}"),
                   (r["factor"] + 0.03, i + (0.15 if seed == 2 else -0.3)), fontsize=7)
a.set_yticks(range(len(names)), names, fontsize=8)
a.set_xticks([0.7, 1.0, 1.3])
a.set_xlim(0.6, 1.5)
a.set_xlabel("true / model plant gain")
a.set_title("50 1/s, 60 fps, scheduled law (o held: RMS; x lost: e at loss; s2 / s5 camera seed)")

for a, dirs, title in ((ax[2], sys.argv[1:3], "50.0 1/s, 1.0 case: the mode grows in the hold with either cell (16x brighter: \"held\")"),
                       (ax[3], sys.argv[3:5], "47.0 1/s, 1.3 case: 2 ms (lost) vs 0.125 ms, same photons (held)")):
    for d in dirs:
        lab = Path(d).name
        F = load_results(Path(d) / "results.h5").frame
        a.plot(F.index.values, F["transport.x"].values * 1e6, lw=0.8, label=f"{lab}: cell x")
    a.set_ylim(-12, 12)
    a.set_xlim(2.0, 8.6)
    a.set_xlabel("t (s)")
    a.set_ylabel("x (um)")
    a.set_title(title)
    a.legend(fontsize=7)
fig.tight_layout()
fig.savefig(here / "s11e_study.png", dpi=110)

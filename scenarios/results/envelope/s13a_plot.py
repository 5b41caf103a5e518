"""s13-a figure (issue 16): what lost the 60 fps 1.3 case, and the runs that remove it.

Left: the plant the robust law drives, s -> y, identified in closed loop (s13a_frf.jsonl, from
s13a_frf.py on the excited runs), against the design model: |P / P_d| per harmonic with the
camera before s13-a (exposure-start extrapolation) and the camera imaging the exposure midpoint, at
44 and 50 1/s, and the camera-start model P_d + k c (lam - lam^2).  Right: the frame's centroid x
in the 50 1/s, true/model gain 1.3 run (camera seed 2) for each change (s13a_timeseries.json).

Usage (repository root):
    python scenarios/results/envelope/s13a_plot.py collect LABEL=RUN_DIR ...   # -> s13a_timeseries.json
    python scenarios/results/envelope/s13a_plot.py                             # -> s13a_study.png
"""
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SERIES = HERE / "s13a_timeseries.json"

if len(sys.argv) > 1 and sys.argv[1] == "collect":
    out = {}
    for spec in sys.argv[2:]:
        label, run = spec.split("=", 1)
        d = np.load(f"{run}/frames.npz")
        C = {k: d["data"][:, i] for i, k in enumerate(d["cols"])}
        out[label] = dict(run=run, t=np.round(C["t"], 5).tolist(), x_um=np.round(C["xm"] * 1e6, 4).tolist(),
                          delta_mV=np.round(C["delta"] * 1e3, 3).tolist())
    SERIES.write_text(json.dumps(out) + "\n")
    sys.exit(0)

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

frf = [json.loads(line) for line in (HERE / "s13a_frf.jsonl").read_text().splitlines() if line.strip()]
series = json.loads(SERIES.read_text())
fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 4.8))
for r in frf:
    old = "camstart" in r["run"]
    a1.errorbar(r["f_hz"], r["mag_ratio"], yerr=r["mag_ratio_se"], marker="o" if old else "s", ms=4, capsize=2,
                ls="-" if old else "--", label=f"{'camera before (exposure start)' if old else 'camera at midpoint'}, "
                                            f"e {r['e']:.0f} 1/s")
    if old and r["e"] > 49:
        a1.plot(r["f_hz"], r["predicted_camera_start"], "k:", lw=2, label="model P_d + c (lam - lam^2), 50 1/s")
a1.axhline(1.0, color="0.5", lw=0.8)
a1.set(xlabel="frequency [Hz]", ylabel="|P / P_design|  (s -> frame centroid)", ylim=(0.7, 1.5),
       title="plant identified in closed loop (5 mV multisine, gain 1.0)")
a1.legend(fontsize=7)
for label, s in series.items():
    a2.plot(s["t"], s["x_um"], lw=0.8, label=label)
a2.set(xlabel="t [s]", ylabel="frame centroid x [um]", ylim=(-15, 15),
       title="50 1/s, true/model gain 1.3, camera seed 2")
a2.legend(fontsize=7, loc="lower left")
fig.tight_layout()
fig.savefig(HERE / "s13a_study.png", dpi=120)
print(f"wrote {HERE / 's13a_study.png'}")

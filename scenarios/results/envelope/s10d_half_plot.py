"""The true cell x while held, per run, one panel per frame rate (issue 16, session 10).

Usage (repository root): python scenarios/results/envelope/s10d_half_plot.py OUT.png LABEL=RUN_DIR ...
(RUN_DIR a run of one_run.py; runs whose label starts with "15" go in the 15 fps panel).
The RMS in the legend is over the recorded samples from HOLD to DONE (the summary's
position_error_rms_um, the device's own measure, differs by a few per cent).
"""
import sys

import h5py
import matplotlib.pyplot as plt
import numpy as np

from components.control.supervisor import Phase

out, runs = sys.argv[1], [a.split("=", 1) for a in sys.argv[2:]]
fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
for label, run in runs:
    with h5py.File(f"{run}/results.h5", "r") as f:
        t = f["time"][:]
        x, phase = f["signals"]["transport"]["x"][:], f["signals"]["controller"]["phase"][:]
    held = (phase >= Phase.HOLD) & (phase <= Phase.DONE)
    t0 = t[np.argmax(held)]
    rms = float(np.sqrt(np.mean(x[held] ** 2))) * 1e6
    ax = axes[0] if label.startswith("15") else axes[1]
    ax.plot(t[held] - t0, x[held] * 1e6, lw=0.8, label=f"{label}: RMS {rms:.3f} um")
for ax, title in zip(axes, ("15 fps", "60 fps")):
    ax.axhline(0.0, color="0.5", lw=0.5)
    ax.set_title(f"{title}, half the row, nominal gain")
    ax.set_xlabel("time since capture [s]")
    ax.legend(fontsize=8)
axes[0].set_ylabel("true cell x [um]")
fig.tight_layout()
fig.savefig(out, dpi=120)
print(f"wrote {out}")

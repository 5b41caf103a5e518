"""Plot the cell position, the differential command and e of envelope runs (s11-d).

Usage (repository root): python scenarios/results/envelope/s11d_trace.py OUT.png T0 T1 LABEL=RUN_DIR [...]
(RUN_DIR: the run folder of one_run.py, with its results.h5).  Prints, per run, the
oscillation's dominant frequency and the peak-to-peak position over the last 0.2 s before
the end (or the loss), and the fraction of frames at the command limit.
"""
import sys

import h5py
import matplotlib.pyplot as plt
import numpy as np

out, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
fig, ax = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
for spec in sys.argv[4:]:
    label, path = spec.split("=", 1)
    with h5py.File(f"{path}/results.h5") as f:
        s = f["signals"]
        t = f["time"][:]
        x = s["transport/x"][:] * 1e6
        delta = s["controller/delta"][:]
        e = s["chip/strain_rate"][:]
        sat = s["controller/saturated"][:]
        phase = s["controller/phase"][:]
    w = (t >= t0) & (t <= t1)
    ax[0].plot(t[w], x[w], lw=0.7, label=label)
    ax[1].plot(t[w], delta[w], lw=0.7, label=label)
    ax[2].plot(t[w], e[w], lw=0.7, label=label)
    held = phase >= 3
    end = t[held][-1] if held.any() else t[-1]
    last = held & (t > end - 0.2)
    xs = x[last] - x[last].mean()
    dt = np.median(np.diff(t[last])) if last.sum() > 2 else np.nan
    spec_ = np.abs(np.fft.rfft(xs)) if last.sum() > 8 else np.array([0.0])
    f_dom = np.fft.rfftfreq(len(xs), dt)[int(np.argmax(spec_[1:])) + 1] if len(spec_) > 1 else np.nan
    print(f"{label}: end {end:.3f} s, last 0.2 s: x p-p {np.ptp(x[last]):.3f} um, dominant {f_dom:.0f} Hz, "
          f"saturated {sat[held].mean():.3f} of held frames, |delta| max {np.abs(delta[held]).max():.4f} V")
ax[0].set_ylabel("cell x [um]")
ax[1].set_ylabel("delta [V]")
ax[2].set_ylabel("chip e [1/s]")
ax[2].set_xlabel("t [s]")
ax[0].legend(fontsize=8)
fig.tight_layout()
fig.savefig(out, dpi=110)

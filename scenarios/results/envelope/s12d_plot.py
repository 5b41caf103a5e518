"""s12-d study plot: (left) the gain interval [k_lo, k_hi] of the 60 fps robust schedules as the
controller interpolates them, on the design model at the frame's real age (T - t_exp / 2 =
15.67 ms) and at T, for session 11's committed rows and the rows of TUNED_YAML...; (right) the
device's x RMS per 0.5 s in the run folders RUN_DIR... (one_run.py results.h5).
Usage (repository root): python scenarios/results/envelope/s12d_plot.py OUT_PNG OLD_YAML NEW_YAML[,LABEL] ... -- RUN_DIR ...
"""
import sys
from pathlib import Path

import h5py
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import yaml

from components.control import robust_law as rl
from components.control.design_plant import PlantDesign, gain_schedule

out, args = sys.argv[1], sys.argv[2:]
cut = args.index("--") if "--" in args else len(args)
yamls, runs = args[:cut], args[cut + 1:]
T = 1.0 / 60.0
fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.6))
es = np.linspace(30.0, 54.0, 97)
for i, spec in enumerate(yamls):
    path, _, label = spec.partition(",")
    tun = yaml.safe_load(Path(path).read_text())
    d0 = PlantDesign(**tun["design"], strain_rate=40.0)
    ga = gain_schedule(tun["plant_gain_schedule"], d0.plant_gain)
    rows = tun["controller"]["robust_schedules"]["60"]
    for lat, ls in ((T - 1e-3, "-"), (T, ":")):
        iv = np.array([rl.gain_interval(rl.plant_polynomials(d0.with_(strain_rate=e, plant_gain=ga(e), latency=lat)),
                                        rl.coefficients_at(rows, e)) for e in es])
        c = f"C{i}"
        a.plot(es, iv[:, 1], ls, color=c, label=f"{label or Path(path).stem}, d = {lat * 1e3:.2f} ms")
        a.plot(es, iv[:, 0], ls, color=c)
for k in (0.7, 1.3):
    a.axhline(k, color="k", lw=0.6)
a.set(xlabel="e [1/s]", ylabel="stable true/model gain k", ylim=(0.6, 1.6), title="robust rows: exact gain interval")
a.legend(fontsize=7)
for run in runs:
    f = h5py.File(Path(run) / "results.h5", "r")
    t, x = f["time"][:], f["signals/transport/x"][:] * 1e6
    edges = np.arange(2.0, t[-1], 0.5)
    rms = [np.sqrt(np.mean(x[(t >= e0) & (t < e0 + 0.5)] ** 2)) for e0 in edges]
    b.semilogy(edges + 0.25, rms, "o-", ms=3, label=Path(run).name)
b.set(xlabel="t [s]", ylabel="x RMS per 0.5 s [um]", title="device runs (60 fps, scheduled law)")
b.legend(fontsize=7)
fig.tight_layout()
fig.savefig(out, dpi=110)
print("wrote", out)

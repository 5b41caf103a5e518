"""The device's plant gain in closed loop, from a run's record, against the commissioned schedule.

x_s(t) = G delta(t - lag) + b + c t fitted by least squares over time windows of a run's
results.h5 (chip.x_stagnation, controller.delta), beside the schedule's G at the chip's
mean e there (the schedule: the tuning file's plant_gain_schedule, or a JSON file with
{"schedule": [...]}).  Closed-loop data: trust it where delta is well excited (an
oscillation), not where delta is a few mV of noise.  Usage (repository root):
python scenarios/results/envelope/identify_gain.py RESULTS.h5 SCHEDULE T0:T1 [T0:T1 ...]
"""
import json
import sys

import h5py
import numpy as np
import yaml

from components.control.design_plant import gain_schedule

f = h5py.File(sys.argv[1])
s, t = f["signals"], f["time"][:]
src = sys.argv[2]
sch = json.load(open(src))["schedule"] if src.endswith(".json") else yaml.safe_load(open(src))["plant_gain_schedule"]
G_at = gain_schedule(sch, sch[0]["plant_gain"])
dt = float(np.median(np.diff(t)))
for a, b in ((float(v) for v in w.split(":")) for w in sys.argv[3:]):
    sel = (t >= a) & (t < b)
    xs, d, e = s["chip"]["x_stagnation"][:][sel], s["controller"]["delta"][:][sel], s["chip"]["strain_rate"][:][sel]
    for lag in (0.0, 0.01):
        k = int(round(lag / dt))
        A = np.column_stack([d[:len(d) - k], np.ones(len(d) - k), np.arange(len(d) - k)])
        c, *_ = np.linalg.lstsq(A, xs[k:], rcond=None)
        print(f"{a}-{b} s, lag {lag * 1e3:.0f} ms: chip e {e.mean():.2f} 1/s; device G {c[0] * 1e6:.1f} um/V, "
              f"schedule G {G_at(e.mean()) * 1e6:.1f} um/V (ratio {c[0] / G_at(e.mean()):.3f}); "
              f"residual {np.std(xs[k:] - A @ c) * 1e6:.3f} um, delta std {d.std():.4f} V")

"""Usage: python scenarios/results/envelope/s7b_record.py RUN_DIR [WINDOW_S] [T_FROM]

Issue 16 part B: a one_run.py record in windows (default 50 ms) from T_FROM (default 2.5 s):
the chip's e and the controller's estimate, the command delta (mean, std), the cell's x
(true, peak-to-peak), the true offset x - xs, the controller's xs estimate against the
chip's, and the valve gaps.  Reads RUN_DIR/results.h5 (the scenario's outputs)."""
import sys

import h5py
import numpy as np

run = sys.argv[1]
win = float(sys.argv[2]) if len(sys.argv) > 2 else 0.05
t0 = float(sys.argv[3]) if len(sys.argv) > 3 else 2.5
with h5py.File(f"{run}/results.h5") as f:
    t = f["time"][:]
    s = {k: {n: f[f"signals/{k}/{n}"][:] for n in f[f"signals/{k}"]} for k in f["signals"]}
c, ch = s["controller"], s["chip"]
x, xs = s["transport"]["x"], ch["x_stagnation"]
print("   t [s]  e_chip  e_est  lvl  delta mean/std [mV]  x mean/p2p [um]  x-xs [um]  xs_est-xs [um]  gaps [um]")
for a in np.arange(t0, t[-1], win):
    m = (t >= a) & (t < a + win)
    if not m.any():
        continue
    d = c["delta"][m] * 1e3
    print(f"  {a:6.3f}  {ch['strain_rate'][m].mean():6.1f} {c['strain_rate_est'][m].mean():6.1f} {c['level'][m].max():4.0f}"
          f"  {d.mean():8.2f} {d.std():7.2f}   {x[m].mean() * 1e6:7.3f} {np.ptp(x[m]) * 1e6:7.3f}"
          f"  {(x[m] - xs[m]).mean() * 1e6:8.3f}  {(c['xs_est'][m] - xs[m]).mean() * 1e6:8.3f}"
          f"  {s['valve_left']['gap'][m].mean() * 1e6:6.2f}/{s['valve_right']['gap'][m].mean() * 1e6:6.2f}")

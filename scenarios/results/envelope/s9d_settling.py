"""Where a held run's position RMS comes from: the true cell x per 1 s window after capture (issue 16).

Reads the results.h5 of a run of one_run.py and prints, per window of device time while the
cell is held (hold to done, as the summary's position_error_rms_um), the mean and RMS of transport.x, the mean of the
chip's stagnation point and of the differential command.  The envelope's RMS is the RMS over
all these windows from capture on, so a slow approach to the centre after capture shows up
as a large RMS with a small settled one.
Usage (repository root): python scenarios/results/envelope/s9d_settling.py RUN_DIR [WINDOW_S]
"""
import sys

import h5py
import numpy as np

from components.control.supervisor import Phase

run, width = sys.argv[1], float(sys.argv[2]) if len(sys.argv) > 2 else 1.0
with h5py.File(f"{run}/results.h5", "r") as f:
    t = f["time"][:]
    get = lambda key: f["signals"][key.split(".")[0]][key.split(".")[1]][:]
    x, phase, xs, delta = get("transport.x"), get("controller.phase"), get("chip.x_stagnation"), get("controller.delta")
held = (phase >= Phase.HOLD) & (phase <= Phase.DONE)
t0 = t[np.argmax(held)]
print(f"{run}: held from t = {t0:.3f} s")
print("  window [s]      x mean [um]  x RMS [um]  xs mean [um]  delta mean [V]")
a = t0
while a < t[held][-1]:
    m = held & (t >= a) & (t < a + width)
    if m.any():
        print(f"  {a:6.2f}-{a + width:6.2f}  {x[m].mean() * 1e6:11.3f}  {np.sqrt((x[m] ** 2).mean()) * 1e6:10.3f}"
              f"  {xs[m].mean() * 1e6:12.3f}  {delta[m].mean():14.5f}")
    a += width

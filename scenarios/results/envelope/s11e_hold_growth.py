"""The cell's x RMS per second of the climb and hold, for one_run.py run folders (issue 16, s11-e).
Shows whether a run "held" for its 5 s is settled or has a growing mode.  Prints one JSON row per
run: the RMS (um) of transport.x in 1 s windows from 3.5 s, the valves' mean gaps and the true and
estimated strain rate there.
Usage (repository root): python scenarios/results/envelope/s11e_hold_growth.py RUN_DIR [RUN_DIR ...]
"""
import json
import sys
from pathlib import Path

import numpy as np

from cosim.results import load_results

for d in sys.argv[1:]:
    F = load_results(Path(d) / "results.h5").frame
    t = F.index.values
    rows = []
    for t0 in np.arange(3.5, t[-1], 1.0):
        m = (t >= t0) & (t < t0 + 1.0)
        if m.sum() < 10:
            break
        rows.append({"t": [round(t0, 2), round(t0 + 1.0, 2)],
                     "x_rms_um": round(float(np.sqrt(np.mean(F["transport.x"].values[m] ** 2))) * 1e6, 3),
                     "gap_left_um": round(float(F["valve_left.gap"].values[m].mean()) * 1e6, 2),
                     "gap_right_um": round(float(F["valve_right.gap"].values[m].mean()) * 1e6, 2),
                     "e": round(float(F["chip.strain_rate"].values[m].mean()), 2),
                     "e_est": round(float(F["controller.strain_rate_est"].values[m].mean()), 2)})
    print(json.dumps({"run": Path(d).name, "windows": rows}))

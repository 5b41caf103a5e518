"""The valve commands' frame-to-frame changes per level, from a main-job results.h5: per level the
RMS and the 90 % quantile of |d command| between successive distinct values (one per frame whose
command changed; the DAC latches them 1 ms later), both valves, and the frames whose command did
not change.  python command_steps.py RESULTS_H5"""
import sys

import numpy as np

from cosim.results import load_results

f = load_results(sys.argv[1]).frame
level = f["controller.level"].to_numpy()
for lv in np.unique(level):
    m = level == lv
    row = [f"level {int(lv)}:"]
    for side in ("left", "right"):
        c = f[f"controller.command_{side}"].to_numpy()[m]
        d = np.diff(c)
        d = np.abs(d[d != 0])
        row.append(f"{side} changes {len(d)}, RMS {np.sqrt(np.mean(d ** 2)):.3e} V, 90 % {np.quantile(d, 0.9):.3e} V")
    print("  ".join(row))

"""Frame-to-frame correlation of the D error (camera.D_meas - cell.D_x, one sample per delivered
frame, the report's last half of each ramp level) in main-job results: per level the lag-1..3
autocorrelations and the variance inflation of the level mean over independent frames,
1 + 2 sum_k (1 - k/n) rho_k (k up to 20).  python d_error_correlation.py RESULTS_H5 [...]"""
import sys

import numpy as np

from components.control.supervisor import Phase
from cosim.results import load_results

for path in sys.argv[1:]:
    f = load_results(path).frame
    t = f.index.to_numpy()
    phase, lost, level = (f[k].to_numpy() for k in ("controller.phase", "controller.lost", "controller.level"))
    D, Dt, found = (f[k].to_numpy() for k in ("camera.D_meas", "cell.D_x", "camera.found"))
    new = np.concatenate([[True], np.diff(D) != 0])
    rows = []
    for lv in np.unique(level[(phase == Phase.RAMP) & (lost < 0.5)]):
        idx = np.flatnonzero((phase == Phase.RAMP) & (lost < 0.5) & (level == lv))
        idx = idx[t[idx] >= 0.5 * (t[idx[0]] + t[idx[-1]])]
        idx = idx[new[idx] & (found[idx] > 0.5)]
        e = D[idx] - Dt[idx]
        e = e - e.mean()
        n = len(e)
        rho = [float(np.dot(e[:-k], e[k:]) / np.dot(e, e)) for k in range(1, 21)]
        infl = 1 + 2 * sum((1 - k / n) * r for k, r in zip(range(1, 21), rho))
        rows.append(f"level {int(lv)}: n {n}, rho1-3 {rho[0]:+.2f} {rho[1]:+.2f} {rho[2]:+.2f}, inflation {infl:.2f}")
    print(path)
    print("\n".join("  " + r for r in rows))

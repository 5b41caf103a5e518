"""Session 9e: the e estimators on the 500 fps climb against the nonlinear valve-chip forms
integrated by Radau (tests/test_strain_rate_estimate.py's climb, continued by a 5 s hold at the
top level), interleaved per frame in one process: error and CPU per frame of the chip-only copy
and of the valve-chip estimate at three re-centring radii.  Usage (repository root):
python scenarios/results/envelope/s9e_climb_ab.py OUT.json"""
import json
import os
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, "tests")
from test_strain_rate_estimate import CHIP, UL_MIN, VALVE, _bias_for_gap  # noqa: E402

from components.control.strain_rate_estimate import StrainRateEstimator, ValveChipStrainRateEstimator  # noqa: E402
from components.fluidics.chip import ChipNetwork  # noqa: E402
from components.valve.plant_response import Assembly, operating_point  # noqa: E402

gap = 30.2e-6
chip_only = StrainRateEstimator(CHIP, gap)
q_cap = 50.0 / chip_only.per_flow
bias = _bias_for_gap(q_cap, gap)
ests = {"chip_only": chip_only}
for r_gap, ratio in ((0.1e-6, 1.05), (0.2e-6, 1.1), (0.5e-6, 1.25)):
    est = ValveChipStrainRateEstimator(CHIP, VALVE, bias, gap)
    est.RECENTRE_GAP, est.RECENTRE_RATIO = r_gap, ratio
    ests[f"valve_chip_{r_gap * 1e6:.1f}um_{ratio}"] = est
a = Assembly(CHIP, VALVE, q_cap, 0.0, bias, True)
X = operating_point(a)
X[:a.nc] = 0.0
for j in range(2):
    X[a.nc + j * a.nv + 1:a.nc + j * a.nv + 3] = (a.valves[j].p.gap_open - gap, 0.0)
for est in ests.values():
    est.command(q_cap, 0.0)
    est.advance(0.0)
k = ChipNetwork.output_names().index("strain_rate")
err = {n: [] for n in ests}
cpu = dict.fromkeys(ests, 0.0)
t0, frames, load = 0.0, 0, [os.getloadavg()[0]]
for q, hold in ((q_cap, 1.0), (2.05038 * UL_MIN, 0.4), (3.14826 * UL_MIN, 0.4), (4.834 * UL_MIN, 5.6)):
    a.q = (q, 0.0)
    for est in ests.values():
        est.command(q, 0.0)
    ts = t0 + np.arange(1, int(round(hold / 2e-3)) + 1) * 2e-3
    sol = solve_ivp(lambda t, x: a.evaluate(x, 0.0)[0], (t0, ts[-1]), X, method="Radau", t_eval=ts, rtol=1e-8, atol=1e-12)
    for j, t in enumerate(sol.t):
        xc, xv = a.unpack(sol.y[:, j])
        e_true = float(a.chip.outputs(0.0, xc, a.chip_inputs(xv))[k])
        frames += 1
        for n, est in ests.items():
            c = time.process_time()
            e = est.advance(t)
            cpu[n] += time.process_time() - c
            if t > 1.0:
                err[n].append(e / e_true - 1.0)
    X, t0 = sol.y[:, -1], ts[-1]
    load.append(os.getloadavg()[0])
rows = {}
for n, est in ests.items():
    e = np.array(err[n])
    rows[n] = dict(climb_error_pct=[round(100 * e[:700].min(), 3), round(100 * e[:700].max(), 3)],
                   hold_error_pct_max_abs=round(100 * np.abs(e[700:]).max(), 3),
                   cpu_us_per_frame=round(1e6 * cpu[n] / frames, 1), centres=getattr(est, "recentred", 0))
    print(n, rows[n], flush=True)
out = dict(command="python scenarios/results/envelope/s9e_climb_ab.py " + sys.argv[1], frames=frames,
           climb="1.0-2.4 s (levels 2.05 / 3.15 / 4.83 uL/min from the capture flow, e T = 0.1 at 500 fps)",
           hold="2.4-7.4 s at 4.83 uL/min", gap_end_um=round(float(a.chip_inputs(a.unpack(X)[1])[2]) * 1e6, 3),
           load_1min=load, estimators=rows)
with open(sys.argv[1], "w") as fh:
    json.dump(out, fh, indent=1)

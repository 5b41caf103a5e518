"""s12-e: the 60 fps robust loop with the valves' DAC latch, linear and exact (issue 16).

The controller computes s_k at the frame instant t_k = k T (T = 1/60 s), but the valve drive
latches its input only at its own update instants j / f_DAC (f_DAC = 1 kHz in
components/data/drive_tue_dacs.yaml), so s_k acts at t_k + tau_k, tau_k = ceil(t_k f_DAC) / f_DAC
- t_k, which cycles 0, 1/3, 2/3 ms at 60 fps / 1 kHz (mean 1/3 ms), on top of the frame's age
L = T - t_exp / 2 (15.667 ms) the rows are designed for.  The loop is then periodic with period
3 frames; it is stable iff the monodromy matrix (the product of the three frame maps) has
spectral radius < 1.  Frame map (exact, continuous saddle + valve lag of design_plant, true gain
k x the model's, G = 1 so the plant input is s):

    z_{k+1} = e^{A T} z_k + e^{A (T - tau_k)} Gam(tau_k) k s_{k-1} + Gam(T - tau_k) k s_k,
    y_k     = H z(t_k - L),  z(t_k - L) from z_{k-1}, s_{k-2}, s_{k-1}, tau_{k-1} the same way,
    D(lam) s_k = -N(lam) y_k  (the law's recursion),   Gam(h) = int_0^h e^{A r} dr B.

The loop is tests/robust_loop.py's periodic_radius; with tau_k = 0 it is robust_loop_radius, the LTI
loop (checked below to 1e-9).

Usage (repository root): python scenarios/results/envelope/s12e_latch_loop.py [TUNING.yaml] [OUT.json]
prints and writes the gain interval (bisected on the radius) of the schedule at e = 40..52 1/s
for: no latch, the 1 kHz latch (periodic), and the LTI loop at the mean latch L + 1/3 ms."""
import json
import math
import sys
from pathlib import Path

import numpy as np
import yaml

from components.control.design_plant import actuator_stages

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "tests"))
from robust_loop import latch_delays, periodic_radius, robust_loop_radius  # noqa: E402


def interval(rows, T, e, lags, latency, taus, lo=0.3, hi=3.0, dk=0.01):
    """[k_lo, k_hi] around 1 where the loop is stable: the first unstable k on a 0.01 grid each way
    from 1, then bisected (the radius need not be monotonic in k)."""
    r = lambda k: periodic_radius(rows, T, e, k, lags, latency, taus)
    if r(1.0) >= 1.0:
        return [math.nan, math.nan]
    out = []
    for sign, end in ((-1.0, lo), (1.0, hi)):
        b = 1.0
        a = b + sign * dk
        while (a - end) * sign < 0 and r(a) < 1.0:
            b, a = a, a + sign * dk
        if (a - end) * sign >= 0:
            out.append(end)
            continue
        for _ in range(30):
            c = 0.5 * (a + b)
            a, b = (c, b) if r(c) >= 1.0 else (a, c)
        out.append(b)
    return [round(v, 4) for v in out]


if __name__ == "__main__":
    tun = Path(sys.argv[1] if len(sys.argv) > 1 else "scenarios/tuned/hold_and_ramp.yaml")
    doc = yaml.safe_load(tun.read_text())
    rows = doc["controller"]["robust_schedules"]["60"]
    des = doc["design"]
    lags = actuator_stages(des["tau_valve"], des["tau_hydraulic"], des["valve_fn"], des["valve_zeta"])
    T, L = 1.0 / 60.0, doc["controller"]["robust_design"]["60"]["latency"]
    taus = latch_delays(T, 1000.0)
    # check: with no latch the lifted loop is the LTI loop of tests/robust_loop.py
    for e, k in ((45.0, 1.3), (50.0, 0.8)):
        a, b = periodic_radius(rows, T, e, k, lags, L, [0.0] * 3), robust_loop_radius(rows, T, e, k, lags, L)
        assert abs(a - b) < 1e-9, (a, b)
    print(f"latch delays at 60 fps / 1 kHz: {[round(t * 1e3, 4) for t in taus]} ms; design latency {L * 1e3:.3f} ms")
    res = []
    for e in (40.0, 44.0, 46.0, 48.0, 49.0, 49.31, 50.0, 51.0, 52.0):
        r = dict(e=e, no_latch=interval(rows, T, e, lags, L, [0.0] * 3),
                 latch_1kHz=interval(rows, T, e, lags, L, taus),
                 lti_mean_latch=interval(rows, T, e, lags, L + np.mean(taus), [0.0] * 3))
        res.append(r)
        print(f"e {e:6.2f}: no latch {r['no_latch']}, 1 kHz latch {r['latch_1kHz']}, LTI at L + mean {r['lti_mean_latch']}")
    if len(sys.argv) > 2:
        Path(sys.argv[2]).write_text(json.dumps(dict(tuning=str(tun), latency=L, taus=taus, rows=res), indent=1))

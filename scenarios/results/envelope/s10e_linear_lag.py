"""Usage (repository root): python scenarios/results/envelope/s10e_linear_lag.py [E ...]

Issue 16, session 10: how much unmodelled actuator phase does the 1000 fps LQG loop (the
controller of `one_run.py 1000 386 F DIR --capture-eT 0.1`, its online weight choice) stand
in the 0.7 / 1.0 / 1.3 gain cases?  The linearised loop (design_plant.closed_loop) with the
true plant's actuator = the design's stages plus one extra first-order lag tau_x (a lag of
tau_x is, below 1 / tau_x, the phase of a pure delay tau_x): spectral radius per case.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

from components.control.design_plant import closed_loop
from components.control.envelope import Plan
from components.control.tuning import _um
from cosim.scenario import instantiate, read_scenario

args = argparse.Namespace(set=[], bracket=None, steps=3, step_hold=0.4, capture_eT=0.1, capture_budget=3.0,
                          hold=5.0, camera="render", junction_distance="1.5 mm")
scen = Path("scenarios/hold_and_ramp.yaml")
spec, raw = read_scenario(scen, Plan(scen, args).overrides(1000.0, "lqg", 386.0, 1.0))
c = instantiate("controller", spec.components["controller"], spec)
c.setup()
p = c.p
T = c.sample_period
print(f"T {T * 1e3:g} ms, latency {p.latency * 1e3:g} ms, tau_valve {p.tau_valve * 1e3:.4f} ms, delta_max {p.delta_max}")
for e in [float(v) for v in (sys.argv[1:] or [250, 300, 340, 386, 420])]:
    d = c._design(e, p.latency)
    K, u_ref = c._lqg(e)
    du = _um(d)
    Ku = K.copy()
    Ku[0, 0] *= 1e-6
    from components.control.design_plant import lqg_gain
    Ku = lqg_gain(du, x_weight=1.0 / (p.lqr_x_ref * 1e6) ** 2, u_weight=1.0 / u_ref ** 2)
    row = []
    for tx in (0.0, 0.25 * T, 0.5 * T, T, 2 * T):
        lags = d.lags + ((tx,) if tx > 0 else ())
        radii = []
        for f in (0.7, 1.0, 1.3):
            M = closed_loop(du, "lqg", None, f, lqr_K=Ku, plant_lags=lags)[0]
            ev = np.linalg.eigvals(M)
            k = int(np.argmax(np.abs(ev)))
            radii.append(f"{abs(ev[k]):.4f}@{abs(np.angle(ev[k])) / (2 * np.pi * T):.0f}Hz")
        row.append(f"tau_x {tx / T:4.2f} T: " + " ".join(radii))
    print(f"e {e:5.0f} (eT {e * T:.3f}) G {d.plant_gain * 1e6:.3f} um/V u_ref {u_ref:.3g} V\n   " + "\n   ".join(row), flush=True)

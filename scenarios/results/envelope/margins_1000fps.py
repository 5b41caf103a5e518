"""Usage (repository root): python scenarios/results/envelope/margins_1000fps.py [E ...]

Is the 1000 fps loss near 470 1/s the controller's own linear design limit?  The LQG loop the
controller runs at 1000 fps (its online weight choice, no 60 fps schedule) linearised on the
design model: spectral radius for true/model gain 0.7 / 1.0 / 1.3 and 0.8 (the device's measured
gap-lag deficit), e = 200 .. 700 1/s."""
import sys
from pathlib import Path
import numpy as np
from components.control.envelope import Plan
from components.control.design_plant import closed_loop, lqg_gain
from components.control.tuning import _um, _gain_margin
from cosim.scenario import read_scenario, instantiate
import argparse

args = argparse.Namespace(set=[], bracket=None, steps=5, step_hold=0.4, capture_eT=0.1, capture_budget=3.0,
                          hold=5.0, camera="render", junction_distance="1.5 mm")
scen = Path("scenarios/hold_and_ramp.yaml")
ov = Plan(scen, args).overrides(1000.0, "lqg", 600.0, 1.0)
spec, raw = read_scenario(scen, ov)
c = instantiate("controller", spec.components["controller"], spec)
c.setup()
p = c.p
import os
if os.environ.get("GE"): p.gain_error = float(os.environ["GE"])
print("sample period", c.sample_period, "latency", p.latency, "sigma_meas", p.sigma_meas, "tau_valve", p.tau_valve,
      "delta_max", p.delta_max, "gain_error", p.gain_error, "schedule used:", bool(c._lqg_schedule))
for e in [float(v) for v in (sys.argv[1:] or [200, 300, 378, 420, 470, 500, 600, 700])]:
    d = c._design(e, p.latency)
    K, u_ref = c._lqg(e)
    Ku = lqg_gain(_um(d), x_weight=1.0 / (p.lqr_x_ref * 1e6) ** 2, u_weight=1.0 / u_ref ** 2)
    kd = _um(d).with_(q_bias=p.q_bias * 1e12, q_position=p.q_position * 1e12)
    loop = lambda f: closed_loop(_um(d), "lqg", None, f, lqr_K=Ku, kalman_design=kd)[0]
    radii = [max(abs(np.linalg.eigvals(loop(f)))) for f in (0.7, 0.8, 1.0, 1.3)]
    gm = _gain_margin(lambda f: max(abs(np.linalg.eigvals(loop(f)))) < 1.0)
    print(f"e {e:6.1f} 1/s  eT {e * c.sample_period:.3f}  G {d.plant_gain * 1e6:8.3f} um/V  u_ref {u_ref:.4g} V  "
          f"radius 0.7/0.8/1.0/1.3: " + " ".join(f"{r:.4f}" for r in radii) + f"  gain margin {gm}", flush=True)

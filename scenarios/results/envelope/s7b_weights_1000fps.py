"""Usage (repository root): python scenarios/results/envelope/s7b_weights_1000fps.py [E ...] [key=value ...]

Issue 16 part B: the 1000 fps predictor law linearised on the controller's own design model
(as margins_1000fps.py), per command weight u_ref: the online choice (choose_lqg_weight, the
grid's cheap end) and fixed, more expensive weights.  Per e and u_ref: the dominant closed-loop
eigenvalue at nominal gain (a negative real one is a frame-to-frame alternation), the spectral
radius for true/model gain 0.7 / 1.0 / 1.3, the stationary position and command RMS under the
design's centroid noise, and the gain margin.  key=value: overrides of the scenario (as one_run.py:
e.g. components.controller.parameters.sigma_meas=5 nm, the 1000 fps camera's centroid noise)."""
import argparse
import sys
from pathlib import Path

import numpy as np

from components.control.design_plant import closed_loop, lqg_gain, noise_response
from components.control.envelope import Plan
from components.control.tuning import _gain_margin, _um
from cosim.scenario import instantiate, read_scenario

args = argparse.Namespace(set=[], bracket=None, steps=5, step_hold=0.4, capture_eT=0.1, capture_budget=3.0,
                          hold=5.0, camera="render", junction_distance="1.5 mm")
scen = Path("scenarios/hold_and_ramp.yaml")
sets = [a for a in sys.argv[1:] if "=" in a]
es = [float(a) for a in sys.argv[1:] if "=" not in a]
spec, raw = read_scenario(scen, Plan(scen, args).overrides(1000.0, "lqg", 600.0, 1.0) + sets)
c = instantiate("controller", spec.components["controller"], spec)
c.setup()
p = c.p
print(f"T {c.sample_period * 1e3:g} ms, latency {p.latency * 1e3:g} ms, sigma_meas {p.sigma_meas * 1e6:g} um, "
      f"tau_valve {p.tau_valve * 1e3:.4f} ms, delta_max {p.delta_max:g} V, x_ref {p.lqr_x_ref * 1e6:g} um")
for e in es or [300, 420, 470, 600]:
    d = c._design(e, p.latency)
    _, chosen = c._lqg(e)
    print(f"e {e:.0f} 1/s, e T {e * c.sample_period:.3f}, G {d.plant_gain * 1e6:.2f} um/V, online u_ref {chosen:.4g} V")
    for u_ref in dict.fromkeys((chosen, 10.0, 1.0, 0.3, 0.1, 0.03)):
        K = lqg_gain(_um(d), x_weight=1.0 / (p.lqr_x_ref * 1e6) ** 2, u_weight=1.0 / u_ref ** 2)
        loop = lambda f: closed_loop(_um(d), "lqg", None, f, lqr_K=K)[0]
        ev = np.linalg.eigvals(loop(1.0))
        dom = ev[np.argmax(abs(ev))]
        radii = [max(abs(np.linalg.eigvals(loop(f)))) for f in (0.7, 1.0, 1.3)]
        nr = noise_response(_um(d), "lqg", None, 1.0, lqr_K=K)
        gm = _gain_margin(lambda f: max(abs(np.linalg.eigvals(loop(f)))) < 1.0)
        print(f"   u_ref {u_ref:8.4g} V  dominant {dom.real:+.3f}{dom.imag:+.3f}j  radius 0.7/1/1.3 "
              + " ".join(f"{r:.3f}" for r in radii)
              + f"  x_rms {nr['x_rms']:.3f} um  u_rms {nr['u_rms'] * 1e3:.2f} mV  gain margin {gm}", flush=True)

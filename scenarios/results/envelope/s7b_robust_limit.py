"""Usage (repository root): python scenarios/results/envelope/s7b_robust_limit.py [E ...]

Issue 16 part B: how low a true/model gain can any predictor-LQG on the 1000 fps design model
stand?  ``tune_lqg`` (the tuner's robust search over the command weight and the filter's
noise intensities, 2 starts) on the controller's own 1000 fps design at e (default 250 and
300 1/s: G of the commissioned schedule, tau_valve 0.098 ms, centroid noise 0.3 um), robust to
the gain factors (0.7, 1, 1.3), (0.5, 1, 1.3) and (0.45, 1, 1.3): the worst radius and the
gain margin [lo, hi] it reaches."""
import argparse
import sys
import time
from pathlib import Path

from components.control.envelope import Plan
from components.control.tuning import tune_lqg
from cosim.scenario import instantiate, read_scenario

args = argparse.Namespace(set=[], bracket=None, steps=5, step_hold=0.4, capture_eT=0.1, capture_budget=3.0,
                          hold=5.0, camera="render", junction_distance="1.5 mm")
scen = Path("scenarios/hold_and_ramp.yaml")
spec, raw = read_scenario(scen, Plan(scen, args).overrides(1000.0, "lqg", 600.0, 1.0))
c = instantiate("controller", spec.components["controller"], spec)
c.setup()
for e in [float(v) for v in sys.argv[1:]] or [250.0, 300.0]:
    d = c._design(e, c.p.latency)
    for gf in ((0.7, 1.0, 1.3), (0.5, 1.0, 1.3), (0.45, 1.0, 1.3)):
        t0 = time.time()
        r = tune_lqg(d, delta_max=c.p.delta_max, gain_factors=gf, starts=2)
        print(f"e {e:g} 1/s (G {d.plant_gain * 1e6:.2f} um/V), gain factors {gf}: radius {r['radius']:.4f}, "
              f"gain margin {r['gain_margin']}, u_ref {r['u_ref']:.3g} V ({time.time() - t0:.0f} s)", flush=True)

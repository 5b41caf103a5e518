"""The LQG's weight at 500 / 1000 fps against its gain margin, noise RMS and command (s11-d).

For each strain rate: the controller of the envelope run (commissioned, G at e as the
controller takes it) and, for the command weights u_ref = ratio x_ref / |G| of
:data:`components.control.tuning.LQG_U_RATIOS`, the LQG loop's gain margin (the plant-gain
factors it is stable for), the worst stationary position / command RMS under the centroid
noise over the gain factors 0.7 / 1.0 / 1.3 (:func:`components.control.design_plant.noise_response`)
and the weight :func:`components.control.tuning.choose_lqg_weight` picks.

Usage (repository root): python scenarios/results/envelope/s11d_weights.py FPS E [E ...]
"""
import argparse
import json
import sys
from pathlib import Path

from components.control.design_plant import lqg_gain, noise_response
from components.control.envelope import Plan
from components.control.tuning import LQG_U_RATIOS, _gain_margin, _um, choose_lqg_weight
from cosim.scenario import instantiate, read_scenario

ap = argparse.ArgumentParser()
ap.add_argument("fps", type=float)
ap.add_argument("e", type=float, nargs="+")
a = ap.parse_args()
args = argparse.Namespace(set=[], bracket=None, steps=3, step_hold=0.4, capture_eT=0.1, capture_budget=3.0,
                          hold=5.0, camera="render", junction_distance="1.5 mm")
scen = Path("scenarios/hold_and_ramp.yaml")
plan = Plan(scen, args)
spec, raw = read_scenario(scen, plan.overrides(a.fps, "lqg", max(a.e), 1.0))
c = instantiate("controller", spec.components["controller"], spec)
c.setup()
p = c.p
for e in a.e:
    d = c._design(e, p.latency)
    du = _um(d)
    chosen = choose_lqg_weight(d, p.delta_max, x_ref=p.lqr_x_ref)
    print(json.dumps(dict(fps=a.fps, e=e, G_um_per_V=d.plant_gain * 1e6, sigma_um=d.sigma_meas * 1e6,
                          tau_valve_ms=d.tau_valve * 1e3, delta_max=p.delta_max, chosen_u_ref=chosen["u_ref"])))
    for r in LQG_U_RATIOS:
        u_ref = r * p.lqr_x_ref / abs(d.plant_gain)
        K = lqg_gain(du, x_weight=1.0 / (p.lqr_x_ref * 1e6) ** 2, u_weight=1.0 / u_ref ** 2)
        gm = _gain_margin(lambda f: noise_response(du, "lqg", None, f, lqr_K=K)["radius"] < 1.0)
        res = [noise_response(du, "lqg", None, f, lqr_K=K) for f in (0.7, 1.0, 1.3)]
        print(json.dumps(dict(e=e, ratio=round(r, 4), u_ref=round(u_ref, 5), gain_margin=gm,
                              x_rms_um=round(max(x["x_rms"] for x in res), 5),
                              u_rms_V=round(max(x["u_rms"] for x in res), 6),
                              radius=round(max(x["radius"] for x in res), 4))))
    sys.stdout.flush()

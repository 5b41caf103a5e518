import argparse, sys, math
from pathlib import Path
import numpy as np
from components.control.design_plant import closed_loop, lqg_gain, gain_schedule
from components.control.envelope import Plan
from components.control.tuning import _um, _gain_margin
from components.control.commissioning import VALVE_START, given_parameters
from components.device import lumped
from components.valve.plant_response import linearise
from cosim.scenario import instantiate, read_scenario
args = argparse.Namespace(set=[], bracket=None, steps=3, step_hold=0.4, capture_eT=0.1, capture_budget=3.0,
                          hold=5.0, camera="render", junction_distance="1.5 mm")
scen = Path("scenarios/hold_and_ramp.yaml")
plan = Plan(scen, args)
spec, raw = read_scenario(scen, plan.overrides(1000.0, "lqg", 386.0, 1.0))
c = instantiate("controller", spec.components["controller"], spec); c.setup(); p = c.p
for e in (300, 325, 340, 386):
    d = c._design(e, p.latency); K, u_ref = c._lqg(e); du = _um(d)
    Ku = lqg_gain(du, x_weight=1.0 / (p.lqr_x_ref * 1e6) ** 2, u_weight=1.0 / u_ref ** 2)
    def rad(f):
        ev = np.linalg.eigvals(closed_loop(du, "lqg", None, f, lqr_K=Ku)[0]); k = int(np.argmax(abs(ev)))
        return abs(ev[k]), abs(np.angle(ev[k])) / (2 * math.pi * 1e-3)
    gm = _gain_margin(lambda f: rad(f)[0] < 1.0, rtol=0.002)
    print(f"e {e}: gain margin {gm}; at the lower edge the mode {rad(gm[0] * 0.99)}")
ctl = raw["components"]["controller"]["parameters"]
bias = float(str(ctl["bias_command"]).split()[0])
_, chip = given_parameters(lumped(raw), "chip")
vspec = raw["components"]["valve_left"]
_, valve = given_parameters({"components": {"valve_left": {**vspec, "parameters": {k: v for k, v in vspec["parameters"].items() if k not in VALVE_START}}}}, "valve_left")
for e, gap in ((325.0, 29.68e-6), (325.0, None)):
    P = linearise(chip, valve, q_main=e / plan.per_flow, bias=bias, held_gap=gap)
    print(e, gap, "G at 10 Hz", P.frequency_response([10.0], per_command=True)[0, 0].real * 1e6, "um/V; schedule", c._gain(e) * 1e6, P.operating)

"""Usage (repository root): python scenarios/results/envelope/s10e_frf.py [FPS E [GAIN_FACTOR]]

Issue 16, session 10: the device's d x_s / d delta against the commissioned design model
xs = G(e) / (1 + s tau_valve) delta, 2-100 Hz, at the operating point of `one_run.py FPS E DIR --capture-eT 0.1`
(the envelope's overrides: commissioned at the capture step's flow).  The device is
components.valve.plant_response.linearise of the chip + two-way valves at the gaps of a hold
(the first step's balance relaxed 5 s towards the flow's, as commissioning does), and also at
the flow's static balance.  Prints gain and phase, device / design.
"""
import argparse
import math
import sys
from pathlib import Path

import numpy as np

from components.control.commissioning import RELAX_TIME, VALVE_START, given_parameters
from components.control.design_plant import gain_schedule
from components.control.envelope import Plan
from components.device import lumped
from components.valve.plant_response import linearise
from cosim.scenario import read_scenario

fps, e = (float(sys.argv[1]), float(sys.argv[2])) if len(sys.argv) > 2 else (1000.0, 386.0)
args = argparse.Namespace(set=[], bracket=None, steps=3, step_hold=0.4, capture_eT=0.1, capture_budget=3.0,
                          hold=5.0, camera="render", junction_distance="1.5 mm")
scen = Path("scenarios/hold_and_ramp.yaml")
plan = Plan(scen, args)
spec, raw = read_scenario(scen, plan.overrides(fps, "lqg", e, 1.0))
ctl = raw["components"]["controller"]["parameters"]
bias = float(str(ctl["bias_command"]).split()[0])
tau = float(str(ctl["tau_valve"]).split()[0])
G_of = gain_schedule(ctl["plant_gain_schedule"], float(str(ctl["plant_gain"]).split()[0]))
_, chip = given_parameters(lumped(raw), "chip")
vspec = raw["components"]["valve_left"]
written = {k: v for k, v in (vspec.get("parameters") or {}).items() if k not in VALVE_START}
_, valve = given_parameters({"components": {"valve_left": {**vspec, "parameters": written}}}, "valve_left")
q1 = float(raw["derived"]["commissioning"]["q_main"].split()[0])
g_first = linearise(chip, valve, q_main=q1, bias=bias).operating["gap_left"]
q = e / plan.per_flow
held = linearise(chip, valve, q_main=q, bias=bias).gap_after(g_first, RELAX_TIME)
freqs = np.array([2, 5, 10, 15, 20, 25, 27, 30, 40, 50, 70, 100.0])
print(f"fps {fps:g}, e {e:g} 1/s, q {q * 6e10:.3f} uL/min, bias {bias:.5f} V, tau_valve {tau * 1e3:.4f} ms, "
      f"design G {G_of(e) * 1e6:.3f} um/V")
for label, hg in (("held gaps", held), ("static balance", None)):
    P = linearise(chip, valve, q_main=q, bias=bias, held_gap=hg)
    H = P.frequency_response(freqs, per_command=True)[:, 0]
    Hd = G_of(e) / (1 + 2j * math.pi * freqs * tau)
    ev = np.linalg.eigvals(P.A)
    slow = sorted(ev, key=lambda z: abs(z))[:8]
    print(f"{label}: gaps {P.operating['gap_left'] * 1e6:.3f} um, model e {P.operating['strain_rate']:.2f} 1/s; "
          f"slowest eigenvalues [1/s]: " + ", ".join(f"{z.real:.3g}{z.imag:+.3g}j" for z in slow))
    for f, h, hd in zip(freqs, H, Hd):
        print(f"   {f:5.0f} Hz  device {abs(h) * 1e6:9.3f} um/V {math.degrees(np.angle(h)):8.2f} deg   "
              f"device/design {abs(h / hd):.4f} {math.degrees(np.angle(h / hd)):7.2f} deg")

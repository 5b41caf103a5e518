"""Usage (repository root): python scenarios/results/envelope/s7b_frf_compare.py [E ...]

Issue 16 part B: does the device's actuator (two-way valves + chip, linearised by
components.valve.plant_response at the static balance of each flow, the bias commissioned for
the 1000 fps run's first step) differ from the controller's design model at the frequencies
a 300-600 1/s loop needs?  The design model is xs = G(e) / (1 + s tau_valve) delta (G the
commissioned schedule at e, tau_valve commissioned at 300 Hz at the lowest flow,
tau_hydraulic 0).  Prints, per e, the device's d xs / d delta [um/V] and phase [deg] at
10 .. 500 Hz and the ratio device / design (magnitude, phase difference).
"""
import argparse
import math
import sys
from pathlib import Path

import numpy as np

from components.control.commissioning import given_parameters, VALVE_START
from components.control.design_plant import gain_schedule
from components.control.envelope import Plan
from components.valve.plant_response import linearise
from cosim.scenario import read_scenario

args = argparse.Namespace(set=[], bracket=None, steps=5, step_hold=0.4, capture_eT=0.1, capture_budget=3.0,
                          hold=5.0, camera="render", junction_distance="1.5 mm")
scen = Path("scenarios/hold_and_ramp.yaml")
plan = Plan(scen, args)
ov = plan.overrides(1000.0, "lqg", 600.0, 1.0)
spec, raw = read_scenario(scen, ov)
ctl = raw["components"]["controller"]["parameters"]
bias = float(str(ctl["bias_command"]).split()[0])
tau = float(str(ctl["tau_valve"]).split()[0])
G_of = gain_schedule(ctl["plant_gain_schedule"], float(str(ctl["plant_gain"]).split()[0]))
_, chip = given_parameters(raw, "chip")
vspec = raw["components"]["valve_left"]
written = {k: v for k, v in (vspec.get("parameters") or {}).items() if k not in VALVE_START}
_, valve = given_parameters({"components": {"valve_left": {**vspec, "parameters": written}}}, "valve_left")
freqs = np.array([10.0, 30.0, 60.0, 100.0, 150.0, 200.0, 300.0, 500.0])
print(f"bias {bias:.4f} V (commissioned at the first step), tau_valve {tau * 1e3:.4f} ms")
for e in [float(v) for v in (sys.argv[1:] or [150, 300, 420, 470, 600])]:
    q = e / plan.per_flow
    P = linearise(chip, valve, q_main=q, bias=bias)
    H = P.frequency_response(freqs, per_command=True)[:, 0]
    G = G_of(e)
    Hd = G / (1 + 2j * math.pi * freqs * tau)
    op = P.operating
    print(f"e {e:.0f} 1/s (model e at the static balance {op['strain_rate']:.1f}), q {q * 6e10:.3f} uL/min, "
          f"gaps {op['gap_left'] * 1e6:.2f}/{op['gap_right'] * 1e6:.2f} um, design G {G * 1e6:.2f} um/V")
    for f, h, hd in zip(freqs, H, Hd):
        print(f"   {f:5.0f} Hz  device {abs(h) * 1e6:8.3f} um/V {math.degrees(np.angle(h)):8.2f} deg   "
              f"device/design {abs(h / hd):.3f} {math.degrees(np.angle(h / hd)):7.2f} deg")

# The frame-rate view: the cell's response over one and two frames of T = 1 ms to a unit delta
# held over the first frame (zero-order hold), device (its linear plant + the saddle
# dx/dt = e (x - xs)) against the design model; a step's harmonics above 500 Hz count here.
from scipy.linalg import expm
T = 1e-3
print("pulse response of the cell's x to 1 V of delta held for one frame (um), device vs design:")
for e in [float(v) for v in (sys.argv[1:] or [150, 300, 420, 470, 600])]:
    P = linearise(chip, valve, q_main=e / plan.per_flow, bias=bias)
    n = P.A.shape[0]
    Cx, Dx = P.C[0:1], P.D[0:1]
    def frames(A, B, Cs, Ds):
        k = A.shape[0]
        Aa = np.zeros((k + 1, k + 1)); Ba = np.zeros((k + 1, 1))
        Aa[:k, :k] = A; Ba[:k] = B
        Aa[k, :k] = -e * Cs.ravel(); Aa[k, k] = e; Ba[k, 0] = -e * float(Ds.ravel()[0])
        M = np.zeros((k + 2, k + 2)); M[:k + 1, :k + 1] = Aa; M[:k + 1, k + 1:] = Ba
        E = expm(M * T)
        Phi, Gam = E[:k + 1, :k + 1], E[:k + 1, k + 1:]
        z1 = Gam[:, 0]; z2 = Phi @ z1
        return z1[k] * 1e6, z2[k] * 1e6
    dev = frames(P.A, P.B, Cx, Dx)
    G = G_of(e)
    des = frames(np.array([[-1 / tau]]), np.array([[1 / tau]]), np.array([[G]]), np.array([[0.0]]))
    print(f"  e {e:.0f}: frame 1 {dev[0]:8.4f} vs {des[0]:8.4f} (ratio {dev[0] / des[0]:.3f}), "
          f"frame 2 {dev[1]:8.4f} vs {des[1]:8.4f} (ratio {dev[1] / des[1]:.3f})")

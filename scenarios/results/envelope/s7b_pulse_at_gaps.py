"""Usage (repository root): python scenarios/results/envelope/s7b_pulse_at_gaps.py E BIAS_V [GAP_UM ...]

Issue 16 part B: the device's response over one frame (T = 1 ms) to a differential command
held for that frame, where the running device has its valve gaps.  The chip + two valves
(components.valve.plant_response.linearise) at the flow of strain rate E (the controller's
chip model), linearised about the static balance and about both gaps held at GAP (as
gain_at_unsettled_gaps.py: chip settled for those gaps, valve current at the bias), each with
the swept flow (two-way valve, the device) and without it (one-way).  The cell obeys
dx/dt = e (x - xs); printed: x after one and two frames per volt [um/V] and the frame-mean of
xs in the first frame, against the design model xs = G(e) / (1 + s tau_valve) delta.
"""
import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.linalg import expm

import components.valve.plant_response as pr
from components.control.commissioning import VALVE_START, given_parameters
from components.control.design_plant import gain_schedule
from components.control.envelope import Plan
from cosim.scenario import read_scenario
from components.device import lumped

T = 1e-3
e, bias, gaps = float(sys.argv[1]), float(sys.argv[2]), [float(v) * 1e-6 for v in sys.argv[3:]]
args = argparse.Namespace(set=[], bracket=None, steps=5, step_hold=0.4, capture_eT=0.1, capture_budget=3.0,
                          hold=5.0, camera="render", junction_distance="1.5 mm")
scen = Path("scenarios/hold_and_ramp.yaml")
plan = Plan(scen, args)
_, raw = read_scenario(scen, plan.overrides(1000.0, "lqg", 600.0, 1.0))
ctl = raw["components"]["controller"]["parameters"]
tau = float(str(ctl["tau_valve"]).split()[0])
G = gain_schedule(ctl["plant_gain_schedule"], float(str(ctl["plant_gain"]).split()[0]))(e)
_, chip = given_parameters(lumped(raw), "chip")
vspec = raw["components"]["valve_left"]
written = {k: v for k, v in (vspec.get("parameters") or {}).items() if k not in VALVE_START}
_, valve = given_parameters({"components": {"valve_left": {**vspec, "parameters": written}}}, "valve_left")
q = e / plan.per_flow
settled = pr.operating_point


def held_gaps(asm, g):
    """Operating point with both gaps at g: chip settled for them, valve current at the bias."""
    settled(asm)
    u = np.array([asm.q[0], asm.q[1], g, g, 0.0, 0.0])
    sysd = asm.chip.system(g, g)
    asm.chip.x[:] = 0.0
    asm.chip.x[:asm.nc] = np.linalg.solve(sysd["A"], -sysd["B"] @ asm.chip.flows_in(u))
    asm.chip.set_input_vector(u)
    for v in asm.valves:
        v.x[1], v.x[2] = v.p.gap_open - g, 0.0
    return np.concatenate([asm.chip.x[:asm.nc]] + [v.x[asm.vs] for v in asm.valves])


def frames(A, B, Cs, Ds):
    """(x after frame 1, after frame 2, mean xs over frame 1) per volt held over frame 1."""
    k = A.shape[0]
    M = np.zeros((k + 3, k + 3))          # plant states, cell x, int xs dt, input
    M[:k, :k], M[:k, k + 2] = A, B.ravel()
    M[k, :k], M[k, k], M[k, k + 2] = -e * Cs.ravel(), e, -e * float(np.ravel(Ds)[0])
    M[k + 1, :k], M[k + 1, k + 2] = Cs.ravel(), float(np.ravel(Ds)[0])
    E1 = expm(M * T)[:k + 2, k + 2]
    M0 = M.copy()
    M0[:, k + 2] = 0.0                   # second frame: command back to 0
    z2 = expm(M0 * T)[:k + 2, :k + 2] @ E1
    return E1[k] * 1e6, z2[k] * 1e6, E1[k + 1] / T * 1e6


des = frames(np.array([[-1 / tau]]), np.array([[1 / tau]]), np.array([[G]]), np.array([[0.0]]))
print(f"e {e:g} 1/s, q {q * 6e10:.3f} uL/min, bias {bias} V; design G {G * 1e6:.2f} um/V: "
      f"x frame 1 {des[0]:.3f}, frame 2 {des[1]:.3f} um/V, mean xs {des[2]:.3f} um/V")
for g in [None] + gaps:
    pr.operating_point = settled if g is None else (lambda asm, g=g: held_gaps(asm, g))
    for two_way in (True, False):
        P = pr.linearise(chip, valve, q_main=q, bias=bias, two_way=two_way)
        dev = frames(P.A, P.B, P.C[0:1], P.D[0:1])
        where = "static balance" if g is None else f"gaps held {g * 1e6:.2f} um"
        print(f"  {where:22s} {'two-way' if two_way else 'one-way'} (gaps {P.operating['gap_left'] * 1e6:.2f}): "
              f"x frame 1 {dev[0]:8.3f} ({dev[0] / des[0]:.3f}x), frame 2 {dev[1]:8.3f} ({dev[1] / des[1]:.3f}x), "
              f"mean xs {dev[2]:8.3f} um/V, G(10 Hz) {P.frequency_response([10.0], per_command=True)[0, 0].real * 1e6:.2f}")
pr.operating_point = settled

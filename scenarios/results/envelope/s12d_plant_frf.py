"""s12-d isolating calculation: the valve + chip plant's frequency response x_s / delta where the
running device has its gaps (gain_at_unsettled_gaps.py's held gaps), against the design model the
robust rows use (G of the commissioned schedule with the valve lag tau_valve, first order).
Usage (repository root): python scenarios/results/envelope/s12d_plant_frf.py Q_UL_MIN BIAS_V GAP_UM E_PER_S
(the 60 fps 50 1/s hold of run k14_50_10_s2: 1.3357 0.6738 30.83 49.66)."""
import sys
from pathlib import Path

import numpy as np
import yaml

import components.valve.plant_response as pr
from components.control.commissioning import VALVE_START
from components.control.design_plant import gain_schedule
from cosim.scenario import given_parameters, read_scenario

q, bias, g, e = float(sys.argv[1]) * 1e-9 / 60, float(sys.argv[2]), float(sys.argv[3]) * 1e-6, float(sys.argv[4])
_, raw = read_scenario(Path("scenarios/hold_and_ramp.yaml"), [])
_, chip = given_parameters(raw, "chip")
vspec = raw["components"]["valve_left"]
written = {k: v for k, v in (vspec.get("parameters") or {}).items() if k not in VALVE_START}
_, valve = given_parameters({"components": {"valve_left": {**vspec, "parameters": written}}}, "valve_left")
settled = pr.operating_point


def held_gaps(asm):
    settled(asm)
    chip_, valves = asm.chip, asm.valves
    u = np.array([asm.q[0], asm.q[1], g, g, 0.0, 0.0])
    sysd = chip_.system(g, g)
    chip_.x[:] = 0.0
    chip_.x[:asm.nc] = np.linalg.solve(sysd["A"], -sysd["B"] @ chip_.flows_in(u))
    chip_.set_input_vector(u)
    for v in valves:
        v.x[1], v.x[2] = v.p.gap_open - g, 0.0
    return np.concatenate([chip_.x[:asm.nc]] + [v.x[asm.vs] for v in valves])


tun = yaml.safe_load(Path("scenarios/tuned/hold_and_ramp.yaml").read_text())
G = gain_schedule(tun["plant_gain_schedule"], tun["design"]["plant_gain"])(e)
tau = tun["design"]["tau_valve"]
fs = [1.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0]
for label, op in (("static balance", settled), (f"gaps held at {g * 1e6:.2f} um", held_gaps)):
    pr.operating_point = op
    P = pr.linearise(chip, valve, q_main=q, bias=bias)
    H = P.frequency_response(fs)[:, 0]          # x_s per differential command volt (the first output)
    print(label)
    for f, h in zip(fs, H):
        m = G / (1 + 2j * np.pi * f * tau)
        print(f"  {f:5.1f} Hz: |H| {abs(h) * 1e6:6.1f} um/V, phase {np.degrees(np.angle(h / m)):+6.2f} deg against the "
              f"model (|model| {abs(m) * 1e6:.1f}), ratio |H|/|model| {abs(h) / abs(m):.3f}")
pr.operating_point = settled

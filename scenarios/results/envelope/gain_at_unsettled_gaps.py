"""Isolating calculation: the plant gain with the valve gaps where the running device has them.

After a level step the two-way valves' gaps settle with the slow membrane/chamber mode
(12-24 s, plant_frf_low_frequency.py), so during a 5 s test level they sit near the
previous level's balance, not at the static balance at the new flow that the commissioned
schedule linearises about.  This linearises the same chip + valves
(components.valve.plant_response.linearise) at the test level's flow twice: about the static
balance (the schedule), and with both gaps held at GAP (the device's, from its record; the
valve current at the bias, the chip settled for those gaps), and prints x_s per differential
volt at 10 Hz.  Usage (repository root):
python scenarios/results/envelope/gain_at_unsettled_gaps.py Q_UL_MIN BIAS_V GAP_UM [GAP_UM ...]
"""
import sys
from pathlib import Path

import numpy as np

import components.valve.plant_response as pr
from components.control.commissioning import VALVE_START
from cosim.scenario import given_parameters, read_scenario

q, bias, gaps = float(sys.argv[1]) * 1e-9 / 60, float(sys.argv[2]), [float(v) * 1e-6 for v in sys.argv[3:]]
_, raw = read_scenario(Path("scenarios/hold_and_ramp.yaml"), [])
_, chip = given_parameters(raw, "chip")
vspec = raw["components"]["valve_left"]
written = {k: v for k, v in (vspec.get("parameters") or {}).items() if k not in VALVE_START}
_, valve = given_parameters({"components": {"valve_left": {**vspec, "parameters": written}}}, "valve_left")
P = pr.linearise(chip, valve, q_main=q, bias=bias)
print(f"static balance: gaps {P.operating['gap_left'] * 1e6:.3f} um, e {P.operating['strain_rate']:.2f} 1/s, "
      f"G(10 Hz) {P.frequency_response([10.0])[0, 0].real * 1e6:.1f} um/V")
settled = pr.operating_point


def held_gaps(asm, g):
    """The operating point with both gaps at g: chip settled for them, valve current at the bias."""
    settled(asm)                                  # valve currents and chip state at the bias
    chip_, valves = asm.chip, asm.valves
    u = np.array([asm.q[0], asm.q[1], g, g, 0.0, 0.0])
    sysd = chip_.system(g, g)
    chip_.x[:] = 0.0
    chip_.x[:asm.nc] = np.linalg.solve(sysd["A"], -sysd["B"] @ chip_.flows_in(u))
    chip_.set_input_vector(u)
    for v in valves:
        v.x[1], v.x[2] = v.p.gap_open - g, 0.0
    return np.concatenate([chip_.x[:asm.nc]] + [v.x[asm.vs] for v in valves])


for g in gaps:
    pr.operating_point = lambda asm, g=g: held_gaps(asm, g)
    P = pr.linearise(chip, valve, q_main=q, bias=bias)
    print(f"gaps held at {g * 1e6:.3f} um: e {P.operating['strain_rate']:.2f} 1/s, "
          f"G(10 Hz) {P.frequency_response([10.0])[0, 0].real * 1e6:.1f} um/V")
pr.operating_point = settled

"""Isolating run: is there a slow valve/chamber mode in the loop's band (issue 16, 0.7 case)?

The commissioned two-way plant of scenarios/hold_and_ramp.yaml (chip + both valves,
components.valve.plant_response.linearise at the commissioned bias) at 0.5-1.3 uL/min:
|H| and phase of x_s per differential volt from 0.003 to 100 Hz relative to 10 Hz (the
schedule's frequency), and the plant's slow time constants.  Usage (repository root):
python scenarios/results/envelope/plant_frf_low_frequency.py
"""
from pathlib import Path

import numpy as np

from components.control.commissioning import VALVE_START
from components.valve.plant_response import linearise
from cosim.scenario import given_parameters, read_scenario
from components.device import lumped

_, raw = read_scenario(Path("scenarios/hold_and_ramp.yaml"), [])
bias = float(str(raw["components"]["controller"]["parameters"]["bias_command"]).split()[0])
_, chip = given_parameters(lumped(raw), "chip")
vspec = raw["components"]["valve_left"]
written = {k: v for k, v in (vspec.get("parameters") or {}).items() if k not in VALVE_START}
_, valve = given_parameters({"components": {"valve_left": {**vspec, "parameters": written}}}, "valve_left")
f = np.array([0.003, 0.01, 0.03, 0.1, 0.3, 0.7, 1.0, 1.7, 3.0, 10.0, 30.0, 100.0])
print(f"bias {bias:.6f} V")
for q in (0.5, 0.8, 1.0, 1.3):
    P = linearise(chip, valve, q_main=q * 1e-9 / 60, bias=bias)
    H = P.frequency_response(f)[:, 0]
    H10 = P.frequency_response([10.0])[0, 0]
    ev = np.linalg.eigvals(P.A)
    slow = sorted(-1.0 / ev.real[np.abs(ev.real) < 50])
    print(f"q {q} uL/min, e {P.operating['strain_rate']:.2f} 1/s: G(10 Hz) {H10.real * 1e6:.1f} um/V, "
          f"static {P.static_gain()[0] * 1e6:.1f} um/V, slow time constants {np.round(slow, 2)} s")
    print("   f [Hz]    " + " ".join(f"{v:7.3g}" for v in f))
    print("   |H|/|H10| " + " ".join(f"{abs(h) / abs(H10):7.4f}" for h in H))
    print("   phase [deg]" + " ".join(f"{np.degrees(np.angle(h / H10)):7.2f}" for h in H))

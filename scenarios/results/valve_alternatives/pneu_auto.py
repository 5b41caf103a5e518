"""Pneumatic valve FRF ratio with the matched control line, against the flow (level_scale)."""
import sys
from cosim.scenario import read_scenario
from components.valve.alternatives import pneumatic_sine
F = (0.1, 1.0, 3.0, 10.0, 30.0, 100.0)
for scale in sys.argv[1:]:
    _, raw = read_scenario("scenarios/hold_and_ramp_pneumatic.yaml", [f"components.controller.parameters.level_scale={scale}"])
    G = float(raw["components"]["controller"]["parameters"]["plant_gain"].split()[0])
    amp = 1e-4
    H = [pneumatic_sine(raw, f, amp) / amp for f in F]
    print(f"level_scale {scale}: line {raw['derived']['control_line']}, static G {G*1e6:.1f} um/V; |H|/|H(0.1)| at {F} Hz:",
          " ".join(f"{h/H[0]:.3f}" for h in H), flush=True)

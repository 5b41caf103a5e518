"""Usage: python scenarios/results/valve_alternatives/pneu_tau.py TAU_MS ...
Pneumatic valve FRF of x_s per command volt for several control-line lags (isolating run)."""
import sys
import numpy as np
from cosim.scenario import read_scenario
from components.valve.alternatives import pneumatic_sine
F = (0.1, 1.0, 3.0, 10.0, 30.0, 100.0)
for tau in sys.argv[1:]:
    ov = [f"components.valve_{s}.parameters.{k}" for s in ("left", "right")
          for k in (f"time_constant={tau} ms", "line_time_constant=0 s")]   # the regulator alone, no line
    _, raw = read_scenario("scenarios/hold_and_ramp_pneumatic.yaml", ov)
    G = float(raw["components"]["controller"]["parameters"]["plant_gain"].split()[0])
    amp = 1e-4
    H = [pneumatic_sine(raw, f, amp) / amp for f in F]
    print(f"tau {tau} ms: static G {G*1e6:.1f} um/V; |H| um/V at {F} Hz:", " ".join(f"{h*1e6:.1f}" for h in H),
          "; ratio to 0.1 Hz:", " ".join(f"{h/H[0]:.2f}" for h in H), flush=True)

"""Usage: python scenarios/results/valve_alternatives/pneu_tau_q.py TAU_MS[:LEVEL_SCALE] ...
Pneumatic valve FRF ratio |H(f)|/|H(0.1 Hz)| against the control-line lag and the flow."""
import sys
from cosim.scenario import read_scenario
from components.valve.alternatives import pneumatic_sine
F = (0.1, 3.0, 10.0, 30.0, 100.0)
for arg in sys.argv[1:]:
    tau, scale = arg.split(":")
    ov = [f"components.valve_{s}.parameters.{k}" for s in ("left", "right")
          for k in (f"time_constant={tau} ms", "line_time_constant=0 s")]   # the regulator alone, no line
    ov.append(f"components.controller.parameters.level_scale={scale}")
    _, raw = read_scenario("scenarios/hold_and_ramp_pneumatic.yaml", ov)
    G = float(raw["components"]["controller"]["parameters"]["plant_gain"].split()[0])
    e = float(raw["derived"]["commissioning"]["strain_rate"])
    amp = 1e-4
    H = [pneumatic_sine(raw, f, amp) / amp for f in F]
    print(f"tau {tau} ms, q {0.5*float(scale):.2f} uL/min (e {e:.1f} 1/s): static G {G*1e6:.1f} um/V; ratio at {F} Hz:",
          " ".join(f"{h/H[0]:.2f}" for h in H), flush=True)

"""Dual valve: commissioned static G vs the time-domain step response of x_s (chip + DualValve).

Usage: python scenarios/results/valve_alternatives/dual_step.py [KEY=VALUE overrides]
The one-way coil it had before d3f8fff: components.valve.parameters.force_constant=2.912 N/A
moving_mass=13.01 g amplifier_gain=0.6322 guide_spring=2118 N/m (each with its full key)."""
import sys
import numpy as np
from cosim.scenario import read_scenario, given_parameters
from components.control.commissioning import operating_flow, controller_parameters
from components.device import lumped
ov = sys.argv[1:]
_, raw = read_scenario("scenarios/hold_and_ramp_dual.yaml", ov)
c = raw["components"]["controller"]["parameters"]
print("commissioned:", c["dual_bias"], c["plant_gain"], raw["derived"]["commissioning"])
bias = float(c["dual_bias"].split()[0]); G = float(c["plant_gain"].split()[0])
q = operating_flow(controller_parameters(raw))
ccls, cp = given_parameters(lumped(raw), "chip"); chip = ccls("chip", **cp)
vcls, vp = given_parameters(raw, "valve"); v = vcls("valve", **{**vp, "ideal_dac": True, "dac_update_rate": 0.0})
dt, step = 1e-4, 1e-3
# settle at the bias (quasi-static start is not available: run 2 s at the bias, 1 ms)
def run(T, cmd, dt):
    out = []
    for k in range(int(round(T / dt))):
        co = chip.get_outputs()
        v.set_inputs(dict(command=cmd, p_gauge_left=co["p_chamber_left"], p_gauge_right=co["p_chamber_right"],
                          R_chamber_left=co["R_chamber_left"], R_chamber_right=co["R_chamber_right"]))
        v.do_step(v.t, dt)
        vo = v.get_outputs()
        chip.set_inputs(dict(q_main=q, q_cell=0.0, gap_left=vo["gap_left"], gap_right=vo["gap_right"],
                             q_displaced_left=vo["q_displaced_left"], q_displaced_right=vo["q_displaced_right"]))
        chip.do_step(chip.t, dt)
        out.append(chip.get_output("x_stagnation"))
    return np.array(out)
vo = v.get_outputs()
chip.set_inputs(dict(q_main=q, q_cell=0.0, gap_left=vo["gap_left"], gap_right=vo["gap_right"]))
chip.do_step(0.0, 100.0)
x0 = run(0.05, bias, dt)
print("drift at the bias over 50 ms:", x0[-1] * 1e6, "um")
x0 = x0[-1]
xs = run(0.5, bias + step, dt) - x0
for t in (1e-3, 5e-3, 20e-3, 50e-3, 0.1, 0.5):
    print(f"t {t*1e3:6.1f} ms: x_s {xs[int(t/dt)-1]*1e6:9.4f} um   static G x step {G*step*1e6:.4f} um")

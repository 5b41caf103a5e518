"""Usage: python scenarios/results/valve_alternatives/tz.py"""
from cosim.scenario import read_scenario, given_parameters
import math
_, raw = read_scenario("scenarios/hold_and_ramp_pneumatic.yaml")
cls, cp = given_parameters(raw, "chip")
vcls, vp = given_parameters(raw, "valve_left")
v = vcls("v", **vp)
g = 17.6e-6
def xs(q, gl, qd):
    c = cls("chip", **cp)
    c.set_inputs(dict(q_main=q, q_cell=0.0, gap_left=gl, gap_right=g, q_displaced_left=qd))
    c.do_step(0.0, 100.0)
    return c.get_outputs()["x_stagnation"]
for q_ul in (0.5, 1.0, 1.3):
    q = q_ul * 1e-9 / 60
    dq = 1e-3 * q
    dh = 1e-3 * g
    sq = (xs(q, g, dq) - xs(q, g, -dq)) / (2 * dq)
    sw = -(xs(q, g + dh, 0) - xs(q, g - dh, 0)) / (2 * dh)    # per closing deflection
    print(q_ul, "uL/min: T_z = A_m dxs/dq / dxs/dw =", v.area * sq / sw, "s; A_m h/(3 q/2) =", v.area*g/(1.5*q))

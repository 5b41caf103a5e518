"""The syringe pump's continuous form as CasADi expressions (hybrid master).

Same model as SyringePump.derivatives/outputs (components.fluidics.pumps, thesis 4.5):
dV/dt = gain q(t), q(t) = q_command (follow mode) or the piecewise-constant / -linear profile
(FlowProfile.rate), held at 0 when the syringe is empty (V >= fill, pushing) or back at its
start (V <= 0, pulling); ``pulse`` fidelity adds the count n (dn/dt = 0, re-set at the
micro-step events) and the critically damped rise V'' = w^2 (n dV - V) - 2 w V' of the
delivered volume, whose rate V' is then the flow q; outputs q, the delivered volume, the
plunger travel and the micro-step frequency.
"""
from __future__ import annotations

import casadi as ca


def piecewise_profile(t, ts, vs, ramps):
    """v(t): 0 before ts[0], v_i on [t_i, t_i+1) (linear to v_i+1 where ramps[i+1]), v_last after."""
    v = float(vs[-1])
    for i in reversed(range(len(ts) - 1)):
        seg = vs[i] + (vs[i + 1] - vs[i]) * (t - ts[i]) / (ts[i + 1] - ts[i]) if ramps[i + 1] else float(vs[i])
        v = ca.if_else(t < ts[i + 1], seg, v)
    return ca.if_else(t < ts[0], 0.0, v)


def pump_function(pump) -> ca.Function:
    """f(t, x, u) -> (dx/dt, y) of a set-up SyringePump."""
    t, x, u = ca.SX.sym("t"), ca.SX.sym("x", len(pump.states)), ca.SX.sym("u", 1)
    prof = pump.profile
    command = u[0] if prof is None else piecewise_profile(t, prof.ts, prof.qs, prof.ramps)
    q = pump.gain * command
    stop = ca.logic_or(ca.logic_and(x[0] >= pump.fill, q > 0), ca.logic_and(x[0] <= 0, q < 0))
    q = ca.if_else(stop, 0.0, q)
    rate = ca.fabs(command) / pump.step_volume
    if pump.pulse:
        w = pump.omega
        dx = ca.vertcat(q, 0.0, x[3], w * w * (x[1] * pump.step_volume - x[2]) - 2 * w * x[3])
        y = ca.vertcat(x[3], x[2], x[2] / pump.area, rate)
    else:
        v = ca.fmin(ca.fmax(x[0], 0.0), pump.fill)
        dx, y = ca.vertcat(q), ca.vertcat(q, v, v / pump.area, rate)
    return ca.Function(f"{pump.name}_equations", [t, x, u], [dx, y], ["t", "x", "u"], ["dx", "y"])

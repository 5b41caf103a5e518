"""The chip network's continuous form as CasADi expressions (the equations the hybrid master integrates).

Same model as components.fluidics.chip (module doc there; thesis 4.2, 4.3.1-4.3.2, eq. 4.9/4.10),
written once symbolically so that a right-hand side and its exact Jacobian cost microseconds
(CasADi SX virtual machine) instead of a numpy Schur complement rebuilt for every new gap pair:

    G_aa p_a = B_a q - G_ac p_c                      (algebraic nodes, solved symbolically)
    C_c dp_c/dt = B_c q - G_cc p_c - G_ca p_a        (compliant nodes)
    q_b = G_b. p                                     (PressureFedChip: what a boundary node delivers)
    d volume_out_side/dt = p_valve/R_v + (1 - w) q_displaced,   w = R2 / (R1 + R2)
    p_chamber = w p_valve + R1 w q_displaced,       d work/dt = sum p_chamber q_displaced

with R1 = R_in + R_gap/2, R2 = R_gap/2 + R_out and R_gap = eq. 4.10 at H = max(gap, leak gap)
(the series truncated after n = 29: the remainder is below 1e-30 of the sum for H/W <= 1).
The numpy path (ChipNetwork.derivatives/outputs, and the exact stepper built from the same
matrices) is checked against this form to round-off in tests/test_hybrid_casadi.py.
"""
from __future__ import annotations

import math

import casadi as ca

from components.fluidics import hydraulics as hy
from components.fluidics.chip import CENTRE, CELL_IN, INLET, N_IN, TOP, VL, VR

_ODD = range(1, 31, 2)


def nan_to(v, default: float):
    """``default`` where v is not finite (an unconnected input is NaN), as the numpy form does.
    Not ``v != v``: CasADi simplifies that to 0 symbolically; if_else_zero does not propagate
    the unused branch."""
    return ca.if_else(ca.fabs(v) < ca.inf, v, default)


def rect_duct_resistance(mu: float, length: float, width: float, height):
    """Eq. 4.10 (hydraulics.rect_duct_resistance) with a symbolic height, either side longer:
    R = 12 mu L / (W H^3) / (1 - (H/W) 192/pi^5 sum_n tanh(n pi W / 2H) / n^5), n odd, the sum
    written as lambda_5 - sum_n 2 e_n / (1 + e_n) / n^5 with e_n = exp(-n pi W / H) (n = 1 .. 29).
    e_n = E^n by E^(n+2) = E^n E^2 from one exp, E = exp(-pi W / H) <= exp(-pi) (relative error
    <= n eps; it underflows to 0 where exp(-n pi W / H) does, to within a denormal)."""
    W, H = ca.fmax(width, height), ca.fmin(width, height)
    aspect = H / W
    E = ca.exp(-math.pi / aspect)
    E2, e, rem = E * E, E, 0.0
    for n in _ODD:
        if n > 1:
            e = e * E2
        rem = rem + 2.0 * e / (1.0 + e) / n ** 5
    series = 192.0 / math.pi ** 5 * (hy._LAMBDA5 - rem)
    return 12.0 * mu * length / (W * H ** 3) / (1.0 - aspect * series)


def chip_function(chip) -> ca.Function:
    """f(t, x, u) -> (dx/dt, y) of a set-up ChipNetwork (or CompliantChipNetwork), y in output order."""
    p, idx, R = chip.p, chip.idx, chip.resistances
    nc, n = chip.nc, len(chip.nodes)
    x = ca.SX.sym("x", nc + 5)
    u = ca.SX.sym("u", len(chip.input_names()))
    q = ca.vertcat(*[nan_to(u[i], 0.0) for i in (0, 1, 4, 5)])
    gaps = (nan_to(u[2], p.gap_left_default), nan_to(u[3], p.gap_right_default))
    Rg = [rect_duct_resistance(p.viscosity, p.valve_land_length, p.valve_land_width, ca.fmax(g, p.leak_gap))
          for g in gaps]
    R1 = [R["valve_inlet_hole"] + 0.5 * r for r in Rg]
    R2 = [R["valve_outlet_hole"] + 0.5 * r for r in Rg]
    Rv = [a + b for a, b in zip(R1, R2)]
    w = [b / r for b, r in zip(R2, Rv)]
    G = ca.SX(chip.G0)
    Bq = ca.SX(chip.Bq)
    for side, node in enumerate((VL, VR)):
        G[idx[node], idx[node]] += 1.0 / Rv[side]
        Bq[idx[node], 2 + side] = w[side]
    c, a = [int(k) for k in chip.comp], [int(k) for k in chip.alg]
    Pc = ca.SX.zeros(n, nc)
    Pq = ca.SX.zeros(n, N_IN)
    for k, j in enumerate(chip.bnd):     # a boundary pressure enters as the source -G[:, b] p_b
        Bq[:, k] = -G[:, j]
        Pq[j, k] = 1.0
    for j, k in enumerate(c):
        Pc[k, j] = 1.0
    if a:
        M = ca.solve(G[a, a], ca.horzcat(Bq[a, :], G[a, c]))
        Pq[a, :] = M[:, :N_IN]
        Pc[a, :] = -M[:, N_IN:]
    Cc = ca.SX(chip.C_all[c])
    if u.numel() > 7:                    # CompliantChipNetwork: extra compliances at the pump-fed nodes
        for k, node in enumerate(chip.source_nodes):
            e = u[6 + k]
            Cc[c.index(idx[node])] += ca.if_else(ca.logic_and(ca.fabs(e) < ca.inf, e > 0), e, 0.0)
    pc = x[:nc]
    if nc:
        G_red = G[c, c] + G[c, a] @ Pc[a, :] if a else G[c, c]
        K = Bq[c, :] - G[c, a] @ Pq[a, :] if a else Bq[c, :]
        dp = (-(0.5 * (G_red + G_red.T)) @ pc + K @ q) / Cc
    else:
        dp = ca.SX(0, 1)
    P = Pc @ pc + Pq @ q
    inflow = [G[j, :] @ P for j in chip.bnd]

    def node(k):
        return P[idx[k]]

    p_ch, R_ch, out = [], [], []
    for side, nd in enumerate((VL, VR)):
        qd = q[2 + side]
        p_ch.append(w[side] * node(nd) + R1[side] * w[side] * qd)
        R_ch.append(w[side] * Pq[idx[nd], 2 + side] + R1[side] * w[side])
        out.append(node(nd) / Rv[side] + (1.0 - w[side]) * qd)
    work = p_ch[0] * q[2] + p_ch[1] * q[3]
    dx = ca.vertcat(dp, out[0], out[1], inflow[0] + inflow[1] if inflow else q[0] + q[1], q[2] + q[3], work)

    q_l = (node(CENTRE) - node(VL)) / R["arm"]
    q_r = (node(CENTRE) - node(VR)) / R["arm"]
    q_top = (node(TOP) - node(CENTRE)) / R["arm_below_junction"]
    q_bot = (node(INLET) - node(CENTRE)) / (R["split"] + R["arm"])
    q_cellch = (node(CELL_IN) - node(TOP)) / R["cell_channel"]
    e = chip.alpha * 0.5 * (q_l + q_r) / (chip.W * chip.D) / chip.W
    tiny = 1e-30
    so, si = q_l + q_r, q_top + q_bot
    imb_out = ca.if_else(so > tiny, ca.fmin(ca.fmax((q_r - q_l) / so, -1.0), 1.0), 0.0)
    imb_in = ca.if_else(si > tiny, ca.fmin(ca.fmax((q_top - q_bot) / si, -1.0), 1.0), 0.0)
    y = ca.vertcat(node(INLET), node(CENTRE), node(VL), node(VR), q_l, q_r, q_top, q_bot, e,
                   chip.dxs * chip.W * imb_out, chip.dys * chip.W * imb_in,
                   ca.dot(Cc, pc) if nc else 0.0, x[nc] + x[nc + 1],
                   node(chip.source_nodes[0]), node(chip.source_nodes[1]), q_cellch, x[nc + 2], Rg[0], Rg[1], p_ch[0], p_ch[1], R_ch[0], R_ch[1],
                   x[nc + 3], x[nc + 4], chip.strain_per_volume * (x[nc] + x[nc + 1] - x[nc + 3]))
    if chip.output_rows is not None:
        y = ca.vertcat(y[chip.output_rows], *inflow)
    assert y.shape[0] == len(chip.output_names())
    return ca.Function(f"{chip.name}_equations", [ca.SX.sym("t"), x, u], [dx, y], ["t", "x", "u"], ["dx", "y"])

"""The +-30 % ceiling for any LTI controller against the committed LQG, per frame rate (issue 16).

For each frame rate: the controller as `cosim envelope` sets it up (its design model: the
commissioned G(e) schedule, tau_valve, one frame of latency), and

* e_max_bound: the highest e at which ANY LTI controller can stabilise the gain ratio
  1.3/0.7 on that design model (components/control/gain_margin_bound.py);
* the same ceiling on the full linearised two-way plant (chip + both valves with their coils,
  plant_response.linearise at the flow of the target e with the gaps of a hold) behind the
  saddle: its zeros and |B| against the design model's;
* at the listed e (default: the target, the measured robust row): K_sup, the committed LQG's
  gain margin [f_lo, f_hi] (closed-loop eigenvalues of plant + filter + predictor law, its
  weights as the controller picks them: the tuning file's schedule at 60 fps, the online
  weight choice elsewhere) and its noise-driven position RMS at nominal gain; and the noise
  cost of the interpolating controller that holds exactly [1, 1.3/0.7] on the bare delayed
  saddle (phi = c lam^2 in the derivation: position RMS sigma ||T||_2, command RMS);
* lqg_robust_linear_per_s: the highest e at which the committed LQG's linearised loop is
  stable for 0.7 and 1.3 (bisection between the robust row and 1.2 x the target, 1 %).

Usage (repository root): python scenarios/results/envelope/s8_bound.py OUT.json
OUT.json is a bounds-only round for merge_rounds.py ("fps": {}, "bounds": per frame rate
p_with_hold, lqg_linear_robust = lqg_robust_linear_per_s, lti_gain_robust, gain_ratio) with
the whole study under "study".
"""
import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
from numpy.polynomial import polynomial as npoly

from components.control.design_plant import closed_loop, lqg_gain, noise_response
from components.control.envelope import Plan
from components.control.gain_margin_bound import (GAIN_RATIO_30, design_gain_ratio_sup, max_strain_rate_bound,
                                                  plant_blaschke, sampled_plant, zeros_and_poles)
from components.control.tuning import _gain_margin, _um, schedule_row_at
from cosim.scenario import instantiate, read_scenario

SCENARIO = Path("scenarios/hold_and_ramp.yaml")
CASES = {15.0: (12.0, 8.1), 60.0: (50.0, 35.0), 500.0: (350.0, 150.0), 1000.0: (600.0, 270.0)}


def controller_at(fps: float, e_test: float):
    high = fps > 60.0
    args = argparse.Namespace(set=[], bracket=None, steps=5 if high else 3, step_hold=0.4,
                              capture_eT=0.1 if high else 0.3, capture_budget=3.0, hold=5.0, camera="render",
                              junction_distance="1.5 mm")
    plan = Plan(SCENARIO, args)
    spec, raw = read_scenario(SCENARIO, plan.overrides(fps, "lqg", e_test, 1.0))
    c = instantiate("controller", spec.components["controller"], spec)
    c.setup()
    return c, plan, raw


def lqg_loop(c, e):
    """f -> closed-loop map of the committed LQG at e (its weights as the controller picks them)."""
    p = c.p
    d = _um(c._design(e, p.latency))
    _, u_ref = c._lqg(e)
    qb, qp = p.q_bias, p.q_position
    if c._lqg_schedule:
        _, qb, qp = schedule_row_at(c._lqg_schedule, e)
    K = lqg_gain(d, x_weight=1.0 / (p.lqr_x_ref * 1e6) ** 2, u_weight=1.0 / u_ref ** 2)
    kd = d.with_(q_bias=qb * 1e12, q_position=qp * 1e12)
    return d, K, kd, u_ref


def interpolating_noise(eT: float, K: float, sigma: float, G: float, n: int = 4000):
    """Position and command RMS under centroid noise sigma for C = 4c/q(lam) on the bare
    delayed saddle x_{k+1} = a x_k - (a-1) G u_k (measured a frame later): T and T/P by
    their impulse responses (power series in lam)."""
    a = math.exp(eT)
    r = (math.sqrt(K) - 1.0) / (math.sqrt(K) + 1.0)
    c = r * a * a
    if c >= 1.0:
        return dict(c=c, x_rms_um=math.inf, u_rms_V=math.inf)
    # T = 4c lam^2 / ((K-1)(1 - c lam^2)^2): series of 1/(1 - c lam^2)^2 = sum (j+1) c^j lam^2j
    t = np.zeros(n)
    j = np.arange((n - 2) // 2)
    t[2 + 2 * j] = 4.0 * c / (K - 1.0) * (j + 1) * c ** j
    b = -(a - 1.0) * G
    tp = npoly.polymul(t[2:], [1.0, -a])[:n] / b        # T / P = T (1 - a lam) / (b lam^2)
    return dict(c=c, x_rms_um=float(sigma * math.sqrt((t ** 2).sum()) * 1e6),
                u_rms_V=float(sigma * math.sqrt((tp ** 2).sum())), T_peak=float(4 * c / ((K - 1) * (1 - c) ** 2)))


def full_plant_blaschke(raw, c, e):
    """|B| of the full linearised two-way plant behind the saddle at the flow of e."""
    from components.control.commissioning import VALVE_START
    from components.valve.plant_response import linearise
    from cosim.scenario import given_parameters

    _, chip = given_parameters(raw, "chip")
    vspec = raw["components"]["valve_left"]
    written = {k: v for k, v in (vspec.get("parameters") or {}).items() if k not in VALVE_START}
    _, valve = given_parameters({"components": {"valve_left": {**vspec, "parameters": written}}}, "valve_left")
    bias = c.p.bias_command
    levels = c.p.levels
    from components.control.supervisor import parse_levels
    q_first = parse_levels(levels)[0][0]
    g_first = linearise(chip, valve, q_main=q_first, bias=bias).operating["gap_left"]
    P0 = linearise(chip, valve, q_main=q_first, bias=bias)
    per_flow = P0.operating["strain_rate"] / q_first
    q = e / per_flow
    gap = linearise(chip, valve, q_main=q, bias=bias).gap_after(g_first, 5.0)
    P = linearise(chip, valve, q_main=q, bias=bias, held_gap=gap)
    e_chip = P.operating["strain_rate"]
    n = P.A.shape[0]
    A = np.zeros((n + 1, n + 1))
    A[0, 0] = e_chip
    A[0, 1:] = -e_chip * P.C[0]
    A[1:, 1:] = P.A
    B = np.vstack([[-e_chip * P.D[0, 0]], P.B])
    T = c.sample_period
    F, Gu, H = sampled_plant(A, B, T, c.p.latency)
    zeros, poles, rel = zeros_and_poles(F, Gu, H)
    Bf = abs(plant_blaschke(F, Gu, H))
    return dict(e_chip=e_chip, q_uL_min=q * 60e9, rel_degree=rel, abs_B=Bf,
                exp_minus_2eT=math.exp(-2 * e_chip * T),
                zeros_outside=[complex(z).real for z in zeros if abs(z) >= 1.0],
                K_sup=((1 + Bf) / (1 - Bf)) ** 2)


out = {}
for fps, (target, row) in CASES.items():
    c, plan, raw = controller_at(fps, target)
    T = c.sample_period
    d0 = c._design(target, c.p.latency)
    e_bound = max_strain_rate_bound(d0)
    rec = dict(e_max_bound_per_s=e_bound, eT_bound=e_bound * T, tau_valve=c.p.tau_valve, latency=c.p.latency,
               sigma_meas=c.p.sigma_meas, lqg_schedule=bool(c._lqg_schedule), points={})
    try:
        rec["full_plant_at_target"] = full_plant_blaschke(raw, c, target)
    except Exception as exc:          # the record says why it is missing
        rec["full_plant_at_target"] = dict(error=f"{type(exc).__name__}: {exc}")
    for e in (row, target):
        d, K, kd, u_ref = lqg_loop(c, e)
        loop = lambda f: closed_loop(d, "lqg", None, f, lqr_K=K, kalman_design=kd)[0]
        lo, hi = _gain_margin(lambda f: max(abs(np.linalg.eigvals(loop(f)))) < 1.0)
        # centroid noise only (no flow fluctuation), as for the interpolating controller
        nr = noise_response(d.with_(q_position=0.0), "lqg", None, 1.0, lqr_K=K, kalman_design=kd)
        rec["points"][f"{e:g}"] = dict(
            eT=e * T, K_sup=design_gain_ratio_sup(c._design(e, c.p.latency)),
            lqg_gain_margin=[lo, hi], lqg_gain_ratio=hi / lo if lo == lo else None, lqg_u_ref_V=u_ref,
            lqg_x_rms_um=nr["x_rms"], lqg_u_rms_V=nr["u_rms"],
            interpolating_30=interpolating_noise(e * T, GAIN_RATIO_30, c.p.sigma_meas, c._gain(e)),
            G_um_per_V=c._gain(e) * 1e6)
    robust = lambda e: all(max(abs(np.linalg.eigvals(closed_loop(d, "lqg", None, f, lqr_K=K, kalman_design=kd)[0])))
                           < 1.0 for d, K, kd, _ in [lqg_loop(c, e)] for f in (0.7, 1.3))
    lo, hi = row, 1.2 * target
    if robust(lo):
        while hi / lo > 1.01:
            mid = math.sqrt(lo * hi)
            lo, hi = (mid, hi) if robust(mid) else (lo, mid)
        rec["lqg_robust_linear_per_s"] = lo
    out[f"{fps:g}"] = rec
    print(f"{fps:g} fps: bound {e_bound:.1f} 1/s (eT {e_bound * T:.4f}); " + json.dumps(rec, default=str), flush=True)
bounds = {k: dict(p_with_hold=math.log(2.0) * float(k), lqg_linear_robust=v.get("lqg_robust_linear_per_s"),
                  lti_gain_robust=v["e_max_bound_per_s"], gain_ratio=GAIN_RATIO_30) for k, v in out.items()}
note = ("bounds only (python scenarios/results/envelope/s8_bound.py): P with hold ln 2 / T; lqg_linear_robust: the "
        "committed LQG's linearised loop stable for 0.7 and 1.3; lti_gain_robust: no LTI controller holds 1.3/0.7 above")
Path(sys.argv[1]).write_text(json.dumps(dict(note=note, fps={}, bounds=bounds, study=out), indent=1, default=str) + "\n")

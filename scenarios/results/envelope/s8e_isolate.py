"""Session 8e isolation: the e estimate's bias on the 500 fps climb, one change at a time.

The chip + both two-way valves at the bias (components.valve.plant_response.Assembly: their
nonlinear continuous forms, delta = 0, integrated by Radau) on the envelope's climb for
`one_run.py 500 181 0.7 --capture-eT 0.1` (capture flow e = 50 1/s, levels 2.05038 / 3.14826 /
4.834 uL/min held 0.4 / 0.4 / 3 s), against an estimator driven by the same commanded flows.
Variants: two_way (the device), no_swept_flow (valves' A_p dx/dt not entering the chip),
gaps_frozen (tips held), each against the chip-only estimator; two_way against the
valve-chip estimator.  Usage (repository root): python scenarios/results/envelope/s8e_isolate.py OUT.json
"""
import json, sys
import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from components.valve.plant_response import Assembly, operating_point
from components.control.strain_rate_estimate import StrainRateEstimator, ValveChipStrainRateEstimator
from components.fluidics.chip import ChipNetwork

CHIP = dict(width=100e-6, viscosity=1e-3, junction_distance=1.5e-3, tube_length_main=0.1, tube_length_cell=0.1,
            syringe_compliance_main=0.0, syringe_compliance_cell=0.0)
VALVE = dict(actuator="A12-17-000A", force_constant=0.2946, resistance=4.0, inductance=0.4e-3, moving_mass=3.5e-3,
             amplifier_gain=0.0341, viscosity=1e-3)
GAP = 30.2e-6
uLmin = 1e-9 / 60
est0 = StrainRateEstimator(CHIP, GAP)
q_cap = 50.0 / est0.per_flow        # e T = 0.1 at 500 fps
T_CAP = 1.0                         # held at the capture flow from rest, as after the device's start
levels = [(q_cap, T_CAP), (2.05038 * uLmin, 0.4), (3.14826 * uLmin, 0.4), (4.834 * uLmin, 3.0)]

def make(q, bias, two_way):
    return Assembly(CHIP, VALVE, q, 0.0, bias, two_way)

def gap_at(q, bias):
    a = make(q, bias, True); X = operating_point(a)
    return a.chip_inputs(a.unpack(X)[1])[2]

bias = brentq(lambda b: gap_at(q_cap, b) - GAP, 0.3, 1.2, xtol=1e-9)

def rest_state(a):
    """As the device starts: the chip at rest, both tips at rest at GAP, the coils at the bias."""
    X = operating_point(a)
    X[:a.nc] = 0.0
    for k in range(2):
        X[a.nc + k * a.nv + 1:a.nc + k * a.nv + 3] = (a.valves[k].p.gap_open - GAP, 0.0)
    return X


def run(two_way, freeze=False, coupled=False):
    a = make(q_cap, bias, two_way)
    X0 = rest_state(a)
    pos = [a.nc + 1, a.nc + a.nv + 1]
    t_all, e_all, g_all, V_all = [], [], [], []
    est = ValveChipStrainRateEstimator(CHIP, VALVE, bias, GAP) if coupled else StrainRateEstimator(CHIP, GAP)
    est.command(q_cap, 0.0)
    est.advance(0.0)
    t0 = 0.0
    x_start = X0[pos].copy()
    for q, hold in levels:
        a.q = (q, 0.0)
        est.command(q, 0.0)
        def f(t, X):
            d = a.evaluate(X, 0.0)[0]
            if freeze:
                d[pos] = 0.0; d[[p + 1 for p in pos]] = 0.0
            return d
        ts = t0 + np.arange(0.0, hold + 1e-12, 2e-3)
        sol = solve_ivp(f, (t0, t0 + hold), X0, method="Radau", t_eval=ts, rtol=1e-8, atol=1e-14 * 0 + 1e-12)
        for k, t in enumerate(sol.t):
            X = sol.y[:, k]
            xc, xv = a.unpack(X)
            uc = a.chip_inputs(xv)
            yc = dict(zip(ChipNetwork.output_names(), a.chip.outputs(0.0, xc, uc)))
            e_hat = est.advance(t) if t > est.t else est.value
            t_all.append(t); e_all.append((yc["strain_rate"], e_hat)); g_all.append(uc[2])
            V_all.append(a.valves[0].area * (X[pos[0]] - x_start[0]) * 2)   # volume swept, both tips (+: tips toward channel)
        X0 = sol.y[:, -1]; t0 += hold
    return np.array(t_all), np.array(e_all), np.array(g_all), np.array(V_all)

out = {"bias_V": bias, "q_capture_m3s": q_cap}
for name, tw, fr, cp in (("two_way", True, False, False), ("no_swept_flow", False, False, False),
                         ("gaps_frozen", True, True, False), ("two_way_valve_chip_estimator", True, False, True)):
    t, e, g, V = run(tw, fr, cp)
    err = e[:, 1] / e[:, 0] - 1.0
    sel = [(T_CAP - 0.01, "end capture"), (T_CAP + 0.39, "end L1"), (T_CAP + 0.79, "end L2"), (T_CAP + 1.0, "0.2 s into test"),
           (T_CAP + 1.3, "0.5 s"), (T_CAP + 1.8, "1.0 s"), (T_CAP + 2.8, "2.0 s"), (T_CAP + 3.79, "3.0 s")]
    rows = []
    for ts, lab in sel:
        k = int(np.argmin(abs(t - ts)))
        rows.append(dict(t_s=round(float(t[k]), 3), e_true=round(float(e[k, 0]), 2), e_hat=round(float(e[k, 1]), 2),
                         err_pct=round(100 * float(err[k]), 2), gap_um=round(1e6 * float(g[k]), 3), swept_nL=round(1e12 * float(V[k]), 4)))
    tst = t >= T_CAP + 0.8
    climb = t >= T_CAP
    out[name] = dict(rows=rows, max_abs_err_pct_climb=round(100 * float(np.abs(err[climb]).max()), 2), max_abs_err_pct_test_level=round(100 * float(np.abs(err[tst]).max()), 2),
                     mean_err_pct_test_level_first_1s=round(100 * float(err[(t >= T_CAP + 0.8) & (t < T_CAP + 1.8)].mean()), 2))
    print(name, json.dumps(out[name], indent=None), flush=True)
json.dump(out, open(sys.argv[1], "w"), indent=1)

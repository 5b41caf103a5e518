"""The LQG's DAREs of the main job (the designs lqr_gain_undelayed solves over a replay of the
controller's recorded inputs, in the order the run asks them): SciPy's solve_discrete_are against
Newton-Kleinman started from the previous grid point's solution (each step one discrete Lyapunov
solve, scipy.linalg.solve_discrete_lyapunov; stopped when the residual stops falling), timed
interleaved, with the relative DARE residual and the gain's relative difference.

    python dare_warm_start.py RECORDING.pkl ROOT REPEATS   # -> one JSON line (per design and summary)
"""
import json
import os
import pickle
import sys
import time

import numpy as np
from scipy.linalg import solve_discrete_are, solve_discrete_lyapunov

sys.path.insert(0, sys.argv[2])
rec = pickle.load(open(sys.argv[1], "rb"))["controller"]
repeats = int(sys.argv[3])
import components.control.controller as ctlmod  # noqa: E402
from components.control.design_plant import saddle_actuator_model, zoh  # noqa: E402

problems = []
orig = ctlmod.lqr_gain_undelayed


def capture(design, x_weight, u_weight):
    A, B = saddle_actuator_model(design.strain_rate, design.plant_gain, design.lags)
    Phi, Gam = zoh(A, B, design.frame_period)
    n = A.shape[0]
    Q = np.zeros((n, n))
    Q[0, 0] = x_weight
    Q += np.eye(n) * 1e-21 * x_weight
    problems.append((Phi, Gam, Q, np.array([[u_weight]])))
    return orig(design, x_weight, u_weight)


ctlmod.lqr_gain_undelayed = capture
comp = ctlmod.TrackerController(*rec["init"][0], **rec["init"][1])
for t_k, u, du, t in rec["frames"]:
    comp.t, comp.du[:] = t, du
    comp.sample(t_k, u.copy())


def residual(Phi, Gam, Q, R, X):
    GX = Gam.T @ X
    F = Phi.T @ X @ Phi - Phi.T @ X.T @ Gam @ np.linalg.solve(R + GX @ Gam, GX @ Phi) + Q - X
    return float(np.abs(F).max() / np.abs(X).max())


def gain(Phi, Gam, R, X):
    return np.linalg.solve(R + Gam.T @ X @ Gam, Gam.T @ X @ Phi)


def newton_kleinman(Phi, Gam, Q, R, X0, tol=0.0, max_steps=8):
    """X of the DARE by Newton-Kleinman from X0 (its gain must stabilise Phi - Gam K), stopped
    when the relative residual is at most tol or stops falling."""
    X, best, steps = X0, np.inf, 0
    for steps in range(1, max_steps + 1):
        K = gain(Phi, Gam, R, X)
        Acl = Phi - Gam @ K
        Xn = solve_discrete_lyapunov(Acl.T, Q + K.T @ R @ K)
        Xn = 0.5 * (Xn + Xn.T)
        r = residual(Phi, Gam, Q, R, Xn)
        if r >= best:
            break
        X, best = Xn, r
        if r <= tol:
            break
    return X, steps


rows, t_sda, t_nk = [], [], []
for i, (Phi, Gam, Q, R) in enumerate(problems):
    X_ref = solve_discrete_are(Phi, Gam, Q, R)
    if i == 0:
        continue
    X_prev = solve_discrete_are(*problems[i - 1])
    tol = residual(Phi, Gam, Q, R, X_ref)          # equal residual: stop at the SDA's
    ts, tn, te = [], [], []
    for rep in range(repeats):
        for which in ((0, 1, 2) if rep % 2 == 0 else (2, 1, 0)):
            c0 = time.process_time()
            if which == 0:
                X_s = solve_discrete_are(Phi, Gam, Q, R)
                ts.append(time.process_time() - c0)
            elif which == 1:
                X_n, steps = newton_kleinman(Phi, Gam, Q, R, X_prev)
                tn.append(time.process_time() - c0)
            else:
                X_e, steps_e = newton_kleinman(Phi, Gam, Q, R, X_prev, tol)
                te.append(time.process_time() - c0)
    K_s, K_n = gain(Phi, Gam, R, X_s), gain(Phi, Gam, R, X_n)
    rows.append({"design": i, "n": Phi.shape[0], "sda_ms": 1e3 * np.median(ts), "nk_ms": 1e3 * np.median(tn),
                 "nk_steps": steps,
                 "nk_equal_residual_ms": 1e3 * np.median(te), "nk_equal_residual_steps": steps_e,
                 "residual_nk_equal": residual(Phi, Gam, Q, R, X_e), "residual_sda": residual(Phi, Gam, Q, R, X_s),
                 "residual_nk": residual(Phi, Gam, Q, R, X_n),
                 "gain_rel_diff": float(np.abs(K_n - K_s).max() / np.abs(K_s).max())})
s = {k: [r[k] for r in rows] for k in rows[0]}
print(json.dumps({"designs": len(problems), "rows": rows,
                  "median_sda_ms": float(np.median(s["sda_ms"])), "median_nk_ms": float(np.median(s["nk_ms"])),
                  "median_nk_equal_residual_ms": float(np.median(s["nk_equal_residual_ms"])),
                  "steps_equal_residual": sorted(set(s["nk_equal_residual_steps"])),
                  "max_residual_sda": max(s["residual_sda"]), "max_residual_nk": max(s["residual_nk"]),
                  "max_gain_rel_diff": max(s["gain_rel_diff"]), "steps": sorted(set(s["nk_steps"])),
                  "load": os.getloadavg()}))

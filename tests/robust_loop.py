"""The closed loop the device runs with the robust law, built independently of the design's
polynomials: the exactly sampled delayed saddle + valve lag in state space and the law's
recursion on its own histories (shared by the robust-law tests)."""

import numpy as np

from components.control.design_plant import saddle_actuator_model
from components.control.gain_margin_bound import sampled_plant
from components.control.robust_law import RobustLaw, controller_polynomials


def robust_loop_radius(rows, T, e, k, lags, latency=None):
    """Spectral radius of the loop at e (the schedule ``rows`` interpolated by RobustLaw), frame
    period T, the position a frame shows ``latency`` old when its command acts (default T),
    true gain k x the model's (G = 1):
    X = (z, y_{k-1}.., s_{k-1}..), y_k = H z_k, s_k = -N.(y_k, y_{k-1}..) - D[1:].s_past."""
    A, B = saddle_actuator_model(e, 1.0, lags)
    F, Gu, H = sampled_plant(A, B, T, T if latency is None else latency)
    N, D = controller_polynomials(RobustLaw(rows).coefficients(e))
    n, ny, ns = F.shape[0], len(N) - 1, len(D) - 1
    srow = np.zeros(n + ny + ns)                    # s_k as a row on X
    srow[:n] = -N[0] * H[0]
    srow[n:n + ny] = -N[1:]
    srow[n + ny:] = -D[1:]
    M = np.zeros((n + ny + ns, n + ny + ns))
    M[:n, :n] = F
    M[:n] += k * np.outer(Gu[:, 0], srow)
    M[n, :n] = H[0]                                 # y history: (y_k, y_{k-1}, ..)
    M[n + 1:n + ny, n:n + ny - 1] = np.eye(ny - 1)
    M[n + ny] = srow                                # s history: (s_k, s_{k-1}, ..)
    M[n + ny + 1:, n + ny:n + ny + ns - 1] = np.eye(ns - 1)
    return float(np.max(np.abs(np.linalg.eigvals(M))))

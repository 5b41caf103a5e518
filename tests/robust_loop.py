"""The closed loop the device runs with the robust law, built independently of the design's
polynomials: the exactly sampled delayed saddle + valve lag in state space and the law's
recursion on its own histories (shared by the robust-law tests)."""

import math

import numpy as np
from scipy.linalg import expm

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


def _phi_gam(A, B, h):
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A * h, B[:, 0] * h
    E = expm(M)
    return E[:n, :n], E[:n, n]


def latch_delays(T, f_dac, frames=3):
    """tau_k for k = 0..frames-1: the wait from the frame instant k T to the next update of a DAC
    at f_dac (0, 1/3, 2/3 ms at 60 fps and 1 kHz; all 0 for a continuous DAC, f_dac <= 0)."""
    if f_dac <= 0:
        return [0.0] * frames
    return [math.ceil(k * T * f_dac - 1e-9) / f_dac - k * T for k in range(frames)]


def periodic_radius(rows, T, e, k, lags, latency, taus):
    """Spectral radius per frame (monodromy ** (1 / len(taus))) of the loop whose command s_k acts
    taus[k mod len(taus)] after the frame instant t_k (the valves' DAC latch), the frame showing
    the position ``latency`` before t_k; true gain k x the model's (G = 1).  Exact frame map:
        z_{k+1} = e^{A T} z_k + e^{A (T - tau_k)} Gam(tau_k) k s_{k-1} + Gam(T - tau_k) k s_k,
        y_k = H z(t_k - latency) (from z_{k-1}, s_{k-2}, s_{k-1}, tau_{k-1} the same way),
        D(lam) s_k = -N(lam) y_k,   Gam(h) = int_0^h e^{A r} dr B;
    the loop is periodic in k and stable iff the product of one period's maps has radius < 1.
    With taus all 0 it is robust_loop_radius."""
    A, B = saddle_actuator_model(e, 1.0, lags)
    nz = A.shape[0]
    H = np.zeros(nz)
    H[0] = 1.0
    N, D = controller_polynomials(RobustLaw(rows).coefficients(e))
    ny, ns = len(N) - 1, len(D) - 1
    assert ns >= 2
    m = T - latency                        # the measurement instant after t_{k-1}
    # state X_k = (z_k, z_{k-1}, y_{k-1}..y_{k-ny}, s_{k-1}..s_{k-ns})
    iz, izp, iy, i_s = 0, nz, 2 * nz, 2 * nz + ny
    dim = 2 * nz + ny + ns
    maps = []
    nt = len(taus)
    for j in range(nt):
        tau, tau_prev = taus[j], taus[j - 1]
        # y_k = H z(t_{k-1} + m) from z_{k-1}, s_{k-2} (until tau_prev), s_{k-1} (after)
        yrow = np.zeros(dim)
        if tau_prev < m:
            P1, g1 = _phi_gam(A, B, tau_prev)
            P2, g2 = _phi_gam(A, B, m - tau_prev)
            yrow[izp:izp + nz] = H @ P2 @ P1
            yrow[i_s + 1] += k * (H @ P2 @ g1)
            yrow[i_s] += k * (H @ g2)
        else:
            P1, g1 = _phi_gam(A, B, m)
            yrow[izp:izp + nz] = H @ P1
            yrow[i_s + 1] += k * (H @ g1)
        srow = -N[0] * yrow
        srow[iy:iy + ny] += -N[1:]
        srow[i_s:i_s + ns] += -D[1:]
        M = np.zeros((dim, dim))
        Pa, ga = _phi_gam(A, B, tau)
        Pb, gb = _phi_gam(A, B, T - tau)
        M[iz:iz + nz, iz:iz + nz] = Pb @ Pa
        M[iz:iz + nz, i_s] += k * (Pb @ ga)
        M[iz:iz + nz] += k * np.outer(gb, srow)
        M[izp:izp + nz, iz:iz + nz] = np.eye(nz)
        M[iy] = yrow
        M[iy + 1:iy + ny, iy:iy + ny - 1] = np.eye(ny - 1)
        M[i_s] = srow
        M[i_s + 1:i_s + ns, i_s:i_s + ns - 1] = np.eye(ns - 1)
        maps.append(M)
    Mon = np.eye(dim)
    for M in maps:
        Mon = M @ Mon
    return float(np.max(np.abs(np.linalg.eigvals(Mon)))) ** (1.0 / nt)

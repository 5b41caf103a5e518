"""The predictor LQG's gains for a block of strain rates at once (issue 14, speed).

The controller's ``lqg`` law designs K_w of delta_k = -K_w w(t_k) per 2 % of e
(:func:`components.control.design_plant.lqr_gain_undelayed`): the ZOH model (Phi, Gam) of w =
(x, a_1, .., a_n) at the frame period and the discrete algebraic Riccati equation (DARE)

    X = Phi' X Phi - Phi' X Gam (R + Gam' X Gam)^-1 Gam' X Phi + Q,
    K_w = (R + Gam' X Gam)^-1 Gam' X Phi.

SciPy's ``solve_discrete_are`` (a generalised Schur decomposition of the symplectic pencil) takes
~1.4 ms per call for these 2-4 state systems, nearly all of it per-call overhead; 27 of them were
~4 % of the main job's CPU.  Here the keys of a block are solved together as stacked arrays by the
structure-preserving doubling algorithm (SDA; Chu, Fan, Lin and Wang, "Structure-preserving
algorithms for periodic discrete-time algebraic Riccati equations", Int. J. Control 77 (2004)
767-788; Lin and Xu, SIAM J. Matrix Anal. Appl. 28 (2006) 26-39):

    A_0 = Phi,  G_0 = Gam R^-1 Gam',  H_0 = Q,
    W_k = I + G_k H_k,
    A_{k+1} = A_k W_k^-1 A_k,   G_{k+1} = G_k + A_k W_k^-1 G_k A_k',   H_{k+1} = H_k + A_k' H_k W_k^-1 A_k,

H_k -> X quadratically (the error falls as rho^(2^k), rho the closed loop's spectral radius)
when (Phi, Gam) is stabilisable and (Q^1/2, Phi) detectable, as for the saddle with its lags.
Hand-written: SciPy has no batched Riccati solver.  Iterated until every member's H changes by at
most ``TOL`` of its largest entry (converged X agree with SciPy's to its own residual, ~1e-11
relative, the tests); a member that does not converge in ``MAX_ITER`` steps raises.
"""
from __future__ import annotations

import numpy as np

from components.control.design_plant import PlantDesign, saddle_actuator_model, zoh
from components.control.tracker import ModelBlock

TOL = 1e-14
MAX_ITER = 60


def solve_dare_stacked(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray:
    """X of the DARE for stacked (A, B, Q, R) (shapes (N, n, n), (N, n, m), (N, n, n), (N, m, m))
    by the doubling algorithm of the module docstring."""
    A, B, Q, R = (np.asarray(M, float) for M in (A, B, Q, R))
    G = B @ np.linalg.solve(R, B.transpose(0, 2, 1))
    H = 0.5 * (Q + Q.transpose(0, 2, 1))
    eye = np.eye(A.shape[1])
    with np.errstate(over="ignore", invalid="ignore"):      # a diverging member ends in the raise below
        X = _doubling(A, G, H, eye)
    if X is None:
        raise np.linalg.LinAlgError("the doubling iteration of the DARE did not converge "
                                    "(an unstabilisable or undetectable member)")
    return X


def _doubling(A, G, H, eye):
    """H_k of the doubling iteration until it converges (None if it does not in MAX_ITER steps)."""
    for _ in range(MAX_ITER):
        W = eye + G @ H
        WA, WG = np.linalg.solve(W, A), np.linalg.solve(W, G)
        H_next = H + A.transpose(0, 2, 1) @ H @ WA
        G = G + A @ WG @ A.transpose(0, 2, 1)
        A = A @ WA
        H_next = 0.5 * (H_next + H_next.transpose(0, 2, 1))
        G = 0.5 * (G + G.transpose(0, 2, 1))
        change = np.abs(H_next - H).max(axis=(1, 2))
        H = H_next
        if not np.isfinite(H).all():
            break
        if (change <= TOL * np.abs(H).max(axis=(1, 2))).all():
            return H
    return None


def undelayed_gains(designs: list[PlantDesign], x_weight: float, u_weights) -> np.ndarray:
    """K_w (shape (N, 1, n)) of :func:`components.control.design_plant.lqr_gain_undelayed` for
    every design (one frame period) with its own u_weight and the same x_weight, from one stacked
    DARE (Q = x_weight (e_0 e_0' + 1e-21 I), R = u_weight).  The ZOH models (Phi, Gam) are the
    block-triangular closed forms of :class:`components.control.tracker.ModelBlock` (the saddle
    row on the lag chain, exact to round-off like ``zoh``'s expm), ``zoh`` per design where the
    model is not of that form (no lags)."""
    A, B = (np.array(M) for M in zip(*(saddle_actuator_model(d.strain_rate, d.plant_gain, d.lags)
                                        for d in designs)))
    T = designs[0].frame_period
    block = ModelBlock.build(A, B, np.zeros_like(A))
    if block is not None:
        Phi, Gam = block.transition(T)
    else:
        Phi, Gam = (np.array(M) for M in zip(*(zoh(a, b, T) for a, b in zip(A, B))))
    n = Phi.shape[1]
    Q = np.eye(n) * 1e-21 * x_weight
    Q[0, 0] += x_weight
    Q = np.broadcast_to(Q, Phi.shape)
    R = np.asarray(u_weights, float).reshape(-1, 1, 1)
    X = solve_dare_stacked(Phi, Gam, Q, R)
    GtX = Gam.transpose(0, 2, 1) @ X
    return np.linalg.solve(R + GtX @ Gam, GtX @ Phi)

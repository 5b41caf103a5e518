"""The widest plant-gain interval ANY linear time-invariant controller can stabilise (issue 16).

Problem
-------
P(z) is the sampled plant from the differential command delta_k to the measured position
y_k = x(t_k - d) (the saddle, the actuator, the ZOH and the camera latency d; see
:mod:`components.control.design_plant`).  It has one unstable pole p = exp(e T) (the
saddle) and zeros zeta_i.  A controller C must stabilise k P for every k in [k1, k2]
(the true / model plant gain unknown to +-30 %: k2 / k1 = 1.3 / 0.7).  What is the largest
K = k2 / k1 any LTI C can reach?  (Tannenbaum, Int. J. Control 32, 1980; Doyle, Francis &
Tannenbaum, "Feedback Control Theory", 1992, ch. 11, for continuous time; here the same
argument in discrete time.)

Derivation
----------
Work in lam = 1/z: the region a closed-loop pole must avoid, |z| >= 1, is the closed unit
disk |lam| <= 1.  There the plant has the pole lam_p = 1/p and the zeros lam_i = 1/zeta_i
with |zeta_i| >= 1, among them lam = 0 once for every step of relative degree (the ZOH's one
step and one per frame of latency: P = b lam^2 / (1 - a lam) for the bare saddle with one
frame of latency, a = exp(e T)).

1. Scale P so that k1 = 1, k2 = K.  With T = PC / (1 + PC) the loop at k = 1,
   1 + k P C = (1 + P C) (1 + (k - 1) T).
   Internal stability at k = 1 makes T analytic in the closed disk; the loop at k is then
   stable iff 1 + (k - 1) T(lam) != 0 there.  For every k in (1, K]: T must avoid the ray
   (-inf, -1/(K - 1)] on the closed disk.
2. Interpolation: T(lam_p) = 1 (P has a pole there that C may not cancel) and T(lam_i) = 0
   with the zero's multiplicity (C may not cancel a non-minimum-phase zero; at lam = 0 a
   causal C has no pole to cancel it with).
3. Conformal map of the slit plane onto the disk: s = 1 + (K - 1) T avoids (-inf, 0], so
   w = sqrt(s) (principal branch) has Re w > 0, and phi = (w - 1)/(w + 1) maps into |phi| < 1.
   phi is analytic in the disk, phi(lam_i) = 0 (w = 1) and phi(lam_p) = (sqrt K - 1)/(sqrt K + 1).
4. Schwarz-Pick: phi = B_z psi with B_z(lam) = prod_i (lam - lam_i)/(1 - conj(lam_i) lam) (the
   Blaschke product of the zeros, |B_z| = 1 on the circle) and |psi| <= 1 (maximum modulus).
   So (sqrt K - 1)/(sqrt K + 1) = |B_z(lam_p)| |psi(lam_p)| <= |B|, B = B_z(lam_p):

       sqrt(k2 / k1) <= (1 + |B|) / (1 - |B|).

   It is tight: psi = constant gives an interpolating T for every K below it (the tests build
   that controller and measure its margin), but as K approaches the bound psi's constant
   approaches modulus 1 and the peak of |T| (the gain from camera noise to position) grows
   without limit.

The bare saddle with ZOH and n steps of relative degree: B = lam_p^n = exp(-n e T), so
sqrt K_sup = coth(n e T / 2); one frame of latency (n = 2): K_sup = coth(e T)^2, and
K = 1.3/0.7 needs e T <= atanh(sqrt(0.7/1.3)) = 0.937.  A zero of the sampled actuator
outside the unit circle adds a factor |(lam_p - lam_i)/(1 - conj(lam_i) lam_p)| < 1 to B.

Only the pole and the zeros enter: noise, the command limit and the controller's order do
not, so this is the ceiling of the +-30 % envelope for the plant model, not a design.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg import eigvals

from components.control.design_plant import PlantDesign, delay_augmented, delay_split, saddle_actuator_model
from components.control.tuning import highest_holdable

GAIN_RATIO_30 = 1.3 / 0.7        # +-30 % plant gain


def sampled_plant(A: np.ndarray, B: np.ndarray, T: float, latency: float):
    """(F, Gu, H) of delta_k -> y_k = x(t_k - latency) for dx/dt = A x + B delta (x the first
    state), delta held over each frame: the delay-augmented model of design_plant."""
    F, Gu = delay_augmented(A, B, T, *delay_split(T, latency))
    H = np.zeros((1, F.shape[0]))
    H[0, 0] = 1.0
    return F, Gu, H


def zeros_and_poles(F: np.ndarray, Gu: np.ndarray, H: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """(finite zeros, poles, relative degree) in z of H (zI - F)^-1 Gu.

    Zeros: the finite generalised eigenvalues of the Rosenbrock pencil
    [[F, Gu], [H, 0]] - z [[I, 0], [0, 0]]; the relative degree (the zeros at z = infinity,
    lam = 0) is the number of states minus the number of finite zeros."""
    n = F.shape[0]
    M = np.block([[F, Gu], [H, np.zeros((1, 1))]])
    N = np.zeros_like(M)
    N[:n, :n] = np.eye(n)
    z = eigvals(M, N)
    z = z[np.isfinite(z) & (np.abs(z) < 1e12)]
    return z, np.linalg.eigvals(F), n - len(z)


def blaschke(lam_p: complex, lam_zeros) -> complex:
    """B = prod_i (lam_p - lam_i)/(1 - conj(lam_i) lam_p) over the zeros in the closed unit disk."""
    b = complex(1.0)
    for li in lam_zeros:
        b *= (lam_p - li) / (1.0 - np.conj(li) * lam_p)
    return b


def gain_ratio_from_blaschke(b: float) -> float:
    """K_sup = ((1 + |B|)/(1 - |B|))^2: the widest k2/k1 (the Schwarz-Pick bound)."""
    b = abs(b)
    return math.inf if b >= 1.0 else ((1.0 + b) / (1.0 - b)) ** 2


def plant_blaschke(F: np.ndarray, Gu: np.ndarray, H: np.ndarray) -> complex:
    """B of the sampled plant: its one unstable pole against its zeros outside the unit circle
    (in lam = 1/z), lam = 0 counted with the relative degree."""
    zeros, poles, rel = zeros_and_poles(F, Gu, H)
    unstable = poles[np.abs(poles) > 1.0 + 1e-12]
    if len(unstable) != 1:
        raise ValueError(f"the bound needs exactly one unstable pole, the plant has {len(unstable)}")
    nmp = [1.0 / z for z in zeros if abs(z) >= 1.0 - 1e-12]
    return blaschke(1.0 / unstable[0], nmp + [0.0] * rel)


def gain_ratio_sup(A: np.ndarray, B: np.ndarray, T: float, latency: float) -> float:
    """The widest k2/k1 any LTI controller stabilises for the continuous plant (A, B)."""
    return gain_ratio_from_blaschke(abs(plant_blaschke(*sampled_plant(A, B, T, latency))))


def design_gain_ratio_sup(design: PlantDesign) -> float:
    """K_sup of the controller's design model (saddle, actuator lags, ZOH, latency) at its e."""
    A, B = saddle_actuator_model(design.strain_rate, design.plant_gain, design.lags)
    return gain_ratio_sup(A, B, design.frame_period, design.latency)


def max_strain_rate_bound(design: PlantDesign, gain_ratio: float = GAIN_RATIO_30, rtol: float = 1e-4) -> float:
    """Largest e for which K_sup(e) >= gain_ratio (K_sup falls with e), by bisection."""
    ok = lambda e: design_gain_ratio_sup(design.with_(strain_rate=e)) >= gain_ratio
    return highest_holdable(ok, 1e-3 / design.frame_period, 5.0 / design.frame_period, rtol)

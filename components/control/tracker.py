"""Cell tracker: frame-to-frame association and a Kalman filter on the saddle flow.

Model (DESIGN.md section 4 "Chip"; :mod:`components.control.design_plant`)
------------------------------------------------------------------
Per axis the state is a linear system with known strain rate e.  The default model is the
plain saddle with the stagnation point as a random walk,

    x axis:  d/dt (x, xs) = (e (x - xs), w_xs),      y axis:  d/dt (y, ys) = (-e (y - ys), w_ys),

plus white velocity noise w_x on the position (flow fluctuation, Brownian motion).  The
controller replaces the x-axis model by the saddle + actuator-lag + offset model of
:func:`components.control.design_plant.estimator_model`, whose known input is the differential
valve command (held between its change instants).  Both are discretised exactly over the
actual interval between exposures: Phi = expm(A dt), input by the augmented exponential,
process noise by Van Loan.  The measurement is the centroid (x, y) with noise sigma.

Strain rate quantised.  The models are built at e quantised on a logarithmic grid of step
``E_QUANTUM`` = 1e-3 (e_q = exp(1e-3 round(ln e / 1e-3)), |e_q / e - 1| <= 5e-4) and kept with
their discretisations per grid point: the controller's e estimate changes every frame, and
rebuilding the model, its eigenbasis and its discretisation every frame was most of the
controller's 3 ms CPU per 60 fps frame (issue 14, scenarios/results/bench/i14_s8b).
The model error this adds, 5e-4 of e, is 20x below the e estimate's own error (~1 %: the
pumps' +-0.35 % and the chip model's parameters, components.control.strain_rate_estimate);
over one frame it moves the predicted position by at most 5e-4 e T exp(e T) |x - xs| (1.1e-4 um
at e T = 0.6 and 0.2 um from the stagnation point).

Interpolated between nodes.  Only every ``NODE_STEP`` = 8th grid point (a node, 0.8 % apart in
e) is discretised exactly; a grid point between two nodes takes their models' Phi, Gam and Qd
interpolated linearly in ln e (:class:`InterpolatedModel`): the main job's e walks through ~350
grid points, one new point every other frame.  The remainder is w (1 - w) / 2 h^2 |d^2 D /
d(ln e)^2| (h = 8e-3) for D = Phi, Gam, Qd, ~1e-5 of D at e T = 1: the tests bound it by a tenth
of what the quantisation itself moves D (half a grid step), over e = 0.5 .. 200 1/s.  An interval
whose continuous model (A, B, Qc) is not linear in ln e at its midpoint to within that same half
step (or 1e-4 of the matrix's largest entry) is built exactly point by point: a jump (the scheduled law's q_bias at its
switch, a schedule's branch) or a sharp kink (a gain schedule's row) falls there.

Association and track management
--------------------------------
* gate: a measurement is associated with the track if its squared Mahalanobis distance
  from the predicted position, nu' S^-1 nu, is below ``gate`` (chi-square, 2 dof;
  13.8 = 99.9 %); otherwise it is rejected as clutter and the frame counts as a miss;
* a track is initiated on the first measurement within ``acquire_half_y`` of the centre
  (x, y from it, xs = ys = 0 with prior sigma ``xs_sigma0``) and confirmed after
  ``n_confirm`` associated frames.  The saddle model holds only near the centre: along an
  inlet arm of the 100 um cross slot the cell approaches at -v/y = 0.69 e at y = 65 um and
  e within 1 % below 20 um (recorded arrival, scenarios/results/envelope.md); a track started
  further out explains the slow approach by moving ys toward the arm and is gated out at
  the centre (issue 16);
* y re-acquisition (``reacquire_y``): a measurement whose x part alone is within the gate
  but whose joint (x, y) distance is not updates x and restarts the y axis at it (y from the
  measurement, ys = 0 +- ``xs_sigma0``).  The y axis only locates the stagnation point for
  capture; its saddle model fails on the arrival (far out in the arm the cell is slower than
  e y; at 15 fps it crosses the saddle region within one or two frames, issue 16), and
  without the restart those frames drag ys and gate the cell out at the centre;
* a missed frame (no cell found, or gated out) coasts: predict without update;
* the track is lost after more than ``max_misses`` consecutive misses, when the position
  standard deviation exceeds ``sigma_lost``, or when the estimate leaves the camera's field
  of view (half-widths ``fov_half_x``, ``fov_half_y`` about the centre).  The x filter's noise
  intensities are a design knob (the tuned LQG rows raise the position intensity to 1e-8 m^2/s
  and more to widen the gain margin: one coasted frame then adds sqrt(q T) ~ 15-20 um to the
  filter's own sigma at 60 fps), so the covariance test is on the physical error: the filter's
  posterior at the last update coasted with the configured physical intensities (``q_position``
  on the position, ``q_xs`` on the offset, the last state).  A filter whose assumed intensities
  are at least the true ones over-bounds its error covariance, so this is an upper bound of the
  true position variance when the design intensities are at least the physical ones (Gelb,
  Applied Optimal Estimation, 1974, sec. 7.2, sensitivity of suboptimal filters).
The tracker does not fail: it reports (``lost``, ``reason``).
"""
from __future__ import annotations

import cmath
import functools
import math
from operator import mul
from dataclasses import dataclass
from enum import IntEnum
from typing import Callable, Sequence

import numpy as np

from components.control.design_plant import van_loan, zoh


class LossReason(IntEnum):
    NONE = 0
    POSITION_ERROR = 1
    VALVE_SATURATION = 2
    MISSED_FRAMES = 3
    COVARIANCE = 4
    FIELD_OF_VIEW = 5


class DiscreteModel:
    """A continuous LTI model (A, B, Qc) with its eigenbasis and its discretisations per
    interval (computed on first use; the formulas are in :class:`LinearKalman`'s docstring)."""

    def __init__(self, A, B, Qc):
        self.A = np.asarray(A, float)
        self.B = np.asarray(B, float).reshape(self.A.shape[0], -1)
        self.Qc = np.asarray(Qc, float)
        self.driven = bool(self.B.any())
        self.modal = None            # (eigenbasis tuple) or False: see LinearKalman._modal_basis
        self.block = None            # (a, s, tail, B_0, W^-1_0, Qc, V^-1 Qc_2 V^-H) of a block-triangular A
        self.transition: dict = {}   # round(dt, 12) -> (Phi, Gam's first column, Gam) as Python floats
        self.noise: dict = {}        # round(dt, 12) -> Qd as Python floats

    MODAL_COND_MAX = 1e6

    def _modal_basis(self):
        """(l, W, W^-1 B, W^-1 Qc W^-H, W^-1) of A as Python lists of complex, or False when W
        is ill-conditioned.  A block-triangular A also keeps (a, s, tail) in ``block``."""
        if self.modal is None:
            B, Qc = self.B.tolist(), self.Qc.tolist()
            basis = _block_triangular_basis(self.A.tolist(), B)
            if basis is None:
                lam, W = np.linalg.eig(self.A)
                if np.all(np.isfinite(W)):
                    try:
                        basis = (lam.astype(complex).tolist(), W.astype(complex).tolist(),
                                 np.linalg.inv(W).astype(complex).tolist())
                    except np.linalg.LinAlgError:
                        pass
            if basis is None or not _cond_1(basis[1], basis[2]) <= self.MODAL_COND_MAX:
                self.modal = False
            else:
                lam, W, Wi = basis[:3]
                if len(basis) > 3:          # block-triangular: the tail's parts are shared
                    Vi = basis[4].Vi
                    ViQ = [[_dot(row, col) for col in zip(*[r[1:] for r in Qc[1:]])] for row in Vi]
                    Qm2 = [[_dot(row, [v.conjugate() for v in other]) for other in Vi] for row in ViQ]
                    self.block = (lam[0].real, basis[3], basis[4], B[0], Wi[0], Qc, Qm2)
                    self.modal = (lam, W, None, None, Wi)
                else:
                    WiB = [[_dot(row, col) for col in zip(*B)] for row in Wi]
                    WiQ = [[_dot(row, col) for col in zip(*Qc)] for row in Wi]
                    Qm = [[_dot(row, [v.conjugate() for v in other]) for other in Wi] for row in WiQ]
                    self.modal = (lam, W, WiB, Qm, Wi)
        return self.modal

    @staticmethod
    def _cached(cache, dt, compute):
        """compute(dt) memoised in the model's cache on dt to 1e-12 s (at most 65 entries)."""
        key = round(dt, 12)
        hit = cache.get(key)
        if hit is None:
            hit = compute(dt)
            if len(cache) > 64:
                cache.clear()
            cache[key] = hit
        return hit

    def _transition(self, dt):
        """(Phi's rows, Gam's first column, Gam's rows) over dt as Python floats, cached per model."""
        return self._cached(self.transition, dt, self._transition_now)

    def _transition_now(self, dt):
        basis = self._modal_basis()
        if not basis:
            Phi, Gam = zoh(self.A, self.B, dt)
            return Phi.tolist(), Gam[:, 0].tolist(), Gam.tolist()
        if self.block is not None:
            Phi, Gam = self._block_transition(dt)
        else:
            lam, W, WiB, _, Wi = basis
            ex = [cmath.exp(l * dt) for l in lam]
            ph = [_phi1(l, dt) for l in lam]
            Wex = [[w * e for w, e in zip(row, ex)] for row in W]
            Phi = [[_dot(row, col).real for col in zip(*Wi)] for row in Wex]
            PB = [[p * v for v in row] for p, row in zip(ph, WiB)]
            Gam = [[_dot(row, col).real for col in zip(*PB)] for row in W]
        return Phi, [row[0] for row in Gam], Gam

    def _block_transition(self, dt):
        """(Phi, Gam) of a block-triangular model: the tail's rows shared (:class:`_Tail`), the
        first row Phi_00 = exp(a dt), Phi_0k = sum_j s_j (exp(l_j dt) - exp(a dt)) (V^-1)_jk,
        Gam_0 = phi(a) B_0 + sum_j s_j (phi(l_j) - phi(a)) (V^-1 B_2)_j, phi(l) = expm1(l dt) / l."""
        a, s, tail, B0 = self.block[:4]
        Phi2, Gam2, ex2, ph2 = tail.transition(dt)
        ea, pa = math.exp(a * dt), _phi1(a, dt)
        d = [sj * (e - ea) for sj, e in zip(s, ex2)]
        g = [sj * (f - pa) for sj, f in zip(s, ph2)]
        Phi = [[ea] + [_dot(d, col).real for col in zip(*tail.Vi)]] + [[0.0] + row for row in Phi2]
        Gam = [[(pa * b0 + _dot(g, col)).real for b0, col in zip(B0, zip(*tail.ViB))]] + Gam2
        return Phi, Gam

    def _noise(self, dt):
        """Qd's rows over dt as Python floats, cached per model."""
        return self._cached(self.noise, dt, self._noise_now)

    def _noise_now(self, dt):
        basis = self._modal_basis()
        if not basis:
            return van_loan(self.A, self.Qc, dt)[1].tolist()
        if self.block is not None:
            return self._block_noise(dt)
        lam, W, _, Qm, _ = basis
        lc = [l.conjugate() for l in lam]
        F = [[q * _phi1(l + c, dt) for q, c in zip(row, lc)] for l, row in zip(lam, Qm)]
        WH = [[v.conjugate() for v in row] for row in W]                 # rows of conj(W)
        Tm = [[_dot(row, w) for w in WH] for row in F]                    # F W^H
        Q = [[_dot(row, col).real for col in zip(*Tm)] for row in W]      # W F W^H
        n = len(Q)
        return [[0.5 * (Q[j][k] + Q[k][j]) for k in range(n)] for j in range(n)]

    def _block_noise(self, dt):
        """Qd of a block-triangular model: the lower block from the tail's basis (:class:`_Tail`)
        and the first row of W F W^H, F_mp = (W^-1 Qc W^-H)_mp phi(l_m + conj l_p), from W's first row (1, s)
        and W^-1's (Qd_0k = Qd_k0: the real part of a Hermitian matrix's row)."""
        a, s, tail, _, Wi0, Qc, Qm2 = self.block
        F2, Q2 = tail.noise(Qm2, dt)
        q = [_dot(Wi0, col) for col in zip(*Qc)]                                # (W^-1 Qc)_0
        m00 = _dot(q, [v.conjugate() for v in Wi0])
        m0 = [_dot(q[1:], [v.conjugate() for v in row]) for row in tail.Vi]      # Qm_0j = conj Qm_j0
        F00 = m00 * _phi1(2.0 * a, dt)
        F0 = [mj * _phi1(a + l.conjugate(), dt) for mj, l in zip(m0, tail.lam)]
        Fc = [mj.conjugate() * _phi1(l + a, dt) for mj, l in zip(m0, tail.lam)]
        r0 = F00 + _dot(s, Fc)                                                  # (W_0 F)_0
        rt = [f + _dot(s, col) for f, col in zip(F0, zip(*F2))]                 # (W_0 F)_j
        q00 = (r0 + _dot(rt, [v.conjugate() for v in s])).real
        q0 = [_dot(rt, [v.conjugate() for v in row]).real for row in tail.V]
        return [[q00] + q0] + [[qk] + row for qk, row in zip(q0, Q2)]


class InterpolatedModel(DiscreteModel):
    """The model at a grid point between two exact ones (``lo`` at ln e_lo, ``hi`` at ln e_hi,
    ln e = (1 - w) ln e_lo + w ln e_hi), interpolated linearly in ln e: (A, B, Qc) = (1 - w) lo's
    + w hi's, and its discretisations the same combination of the nodes', Phi = (1 - w) Phi_lo +
    w Phi_hi, Gam and Qd alike (Qd stays symmetric and positive semi-definite: a convex
    combination).  Used only where the continuous models are linear in ln e between the nodes
    (SaddleTracker._interval); the error is then the interpolation remainder, w (1 - w) / 2
    h^2 |d^2 Phi / d(ln e)^2| with h = ln(e_hi / e_lo) (module docstring)."""

    def __init__(self, lo: DiscreteModel, hi: DiscreteModel, w: float):
        # DiscreteModel's attributes, with A and Qc interpolated on first use (the filter needs
        # only the discretisations, B's shape and ``driven``)
        self.nodes = (lo, hi, w)
        self.B = lo.B + w * (hi.B - lo.B)
        self.driven = bool(self.B.any())
        self.modal = None
        self.block = None
        self.transition: dict = {}
        self.noise: dict = {}

    @functools.cached_property
    def A(self) -> np.ndarray:
        lo, hi, w = self.nodes
        return lo.A + w * (hi.A - lo.A)

    @functools.cached_property
    def Qc(self) -> np.ndarray:
        lo, hi, w = self.nodes
        return lo.Qc + w * (hi.Qc - lo.Qc)

    def _transition_now(self, dt):
        lo, hi, w = self.nodes
        (P0, _, G0), (P1, _, G1) = lo._transition(dt), hi._transition(dt)
        Gam = _lerp_rows(G0, G1, w)
        return _lerp_rows(P0, P1, w), [row[0] for row in Gam], Gam

    def _noise_now(self, dt):
        lo, hi, w = self.nodes
        return _lerp_rows(lo._noise(dt), hi._noise(dt), w)


def _lerp_rows(a: list, b: list, w: float) -> list:
    """(1 - w) a + w b of two matrices given as lists of rows of floats (as x + w (y - x))."""
    return [[x + w * (y - x) for x, y in zip(ra, rb)] for ra, rb in zip(a, b)]


def _linear_between(M, M_lo, M_hi, w: float, tol: float, n_step: int) -> bool:
    """Is M (the grid point's) within max(tol max|M|, |M_hi - M_lo| / (2 n_step)) of (1 - w) M_lo
    + w M_hi elementwise?  The second bound is half a grid step of the nodes' mean slope: what
    quantising e to the grid already moves M by, so interpolating at most doubles that; a jump
    between the nodes (the scheduled law's switch of q_bias, a schedule's branch) fails it.

    On Python floats, element by element: the operations of the numpy expression
    |M_lo + w (M_hi - M_lo) - M| <= maximum(tol max|M|, |M_hi - M_lo| / (2 n_step)) in its order,
    so the same answer (NaN and inf included), in 0.4x its time for a 3 x 3 matrix (numpy's
    per-call cost dominated; six checks per node interval, issue 14)."""
    m, lo, hi = (np.asarray(X, float).ravel().tolist() for X in (M, M_lo, M_hi))
    scale = tol * max(map(abs, m))
    half = 2 * n_step
    for a, b, c in zip(lo, hi, m):
        d = b - a
        bound = abs(d) / half
        if bound < scale:
            bound = scale
        if not abs(a + w * d - c) <= bound:
            return False
    return True


class _Tail:
    """The lower block A2 of a block-triangular model (its lag chain and offset, which do not
    depend on e) with B's rows on it: eigenbasis A2 = V diag(l) V^-1 and, per interval,
    Phi_2 = V diag(exp(l dt)) V^-1 and Gam_2 = V diag(expm1(l dt) / l) V^-1 B_2, shared by
    every strain rate's model."""

    def __init__(self, lam: list, V: list, Vi: list, B2: list):
        self.lam, self.V, self.Vi = lam, V, Vi
        self.ViB = [[_dot(row, col) for col in zip(*B2)] for row in Vi]
        self.steps: dict = {}

    def transition(self, dt: float) -> tuple:
        """(Phi_2, Gam_2, exp(l dt), expm1(l dt) / l) over dt (cached on dt to 1e-12 s)."""
        key = round(dt, 12)
        hit = self.steps.get(key)
        if hit is None:
            ex = [cmath.exp(l * dt) for l in self.lam]
            ph = [_phi1(l, dt) for l in self.lam]
            Phi = [[_dot([v * e for v, e in zip(row, ex)], col).real for col in zip(*self.Vi)] for row in self.V]
            Gam = [[_dot([v * f for v, f in zip(row, ph)], col).real for col in zip(*self.ViB)] for row in self.V]
            hit = (Phi, Gam, ex, ph)
            if len(self.steps) > 64:
                self.steps.clear()
            self.steps[key] = hit
        return hit

    def noise(self, Qm2: list, dt: float) -> tuple:
        """(F_2, Qd_2): F_2 = [Qm2_jp phi(l_j + conj l_p)] and Qd_2 = V F_2 V^H (symmetrised), the
        lower block's Qd for Qm2 = V^-1 Qc_2 V^-H (the model's: its noise varies with e)."""
        lc = [l.conjugate() for l in self.lam]
        F = [[q * _phi1(l + c, dt) for q, c in zip(row, lc)] for l, row in zip(self.lam, Qm2)]
        WH = [[v.conjugate() for v in row] for row in self.V]
        Tm = [[_dot(row, w) for w in WH] for row in F]
        Q = [[_dot(row, col).real for col in zip(*Tm)] for row in self.V]
        n = len(Q)
        return F, [[0.5 * (Q[j][k] + Q[k][j]) for k in range(n)] for j in range(n)]


_TAILS: dict = {}      # (A2, B2) entries -> _Tail, or False (A2 not diagonalisable by eig)


def _tail(A2: list, B2: list):
    """The :class:`_Tail` of (A2, B2), kept per matrix pair, or False when the eigenvector
    matrix of A2 is singular or not finite."""
    key = (tuple(map(tuple, A2)), tuple(map(tuple, B2)))
    hit = _TAILS.get(key)
    if hit is None:
        lam, V = np.linalg.eig(np.array(A2))
        hit = False
        if np.all(np.isfinite(V)):
            try:
                hit = _Tail(lam.astype(complex).tolist(), V.astype(complex).tolist(),
                            np.linalg.inv(V).astype(complex).tolist(), B2)
            except np.linalg.LinAlgError:
                pass
        if len(_TAILS) > 256:
            _TAILS.clear()
        _TAILS[key] = hit
    return hit


def _block_triangular_basis(A: list, B: list):
    """(l, W, W^-1, s, tail) as Python lists of A = [[a, r'], [0, A2]] (first column zero below
    the diagonal: the saddle row on top of states that do not see it, the tracker's x and y
    models), from the eigenbasis of A2 (:class:`_Tail`); None when A has not that form or
    l_j = a.

    Eigenvectors: (1, 0) for l = a, and (s_j, V_j) for l_j of A2 with s_j = r'V_j / (l_j - a);
    so W = [[1, s'], [0, V]] and W^-1 = [[1, -s'V^-1], [0, V^-1]] (no eig of A itself)."""
    if len(A) < 2 or any(row[0] != 0.0 for row in A[1:]):
        return None
    tail = _tail([row[1:] for row in A[1:]], B[1:])
    if tail is False:
        return None
    lam2, V, Vi = tail.lam, tail.V, tail.Vi
    a, r = A[0][0], A[0][1:]
    if any(l == a for l in lam2):
        return None
    s = [_dot(r, col) / (l - a) for l, col in zip(lam2, zip(*V))]
    W = [[1.0 + 0j] + s] + [[0j] + row for row in V]
    Wi = [[1.0 + 0j] + [-_dot(s, col) for col in zip(*Vi)]] + [[0j] + row for row in Vi]
    return [complex(a)] + lam2, W, Wi, s, tail


def _phi1(z: complex, dt: float) -> complex:
    """expm1(z dt) / z, dt where z == 0 (expm1 of a complex argument by its real and imaginary
    parts: expm1(x) cos y - 2 sin^2(y / 2) + i exp(x) sin y)."""
    if z == 0:
        return dt
    x, y = z.real * dt, z.imag * dt
    if y == 0.0:
        return math.expm1(x) / z
    return complex(math.expm1(x) * math.cos(y) - 2.0 * math.sin(0.5 * y) ** 2, math.exp(x) * math.sin(y)) / z


def _cond_1(W: list, Wi: list) -> float:
    """|W|_1 |W^-1|_1 (largest column sums of the moduli)."""
    return max(sum(abs(v) for v in col) for col in zip(*W)) * max(sum(abs(v) for v in col) for col in zip(*Wi))


class LinearKalman:
    """Kalman filter of a continuous-time LTI model sampled at arbitrary intervals.

    dx/dt = A x + B u + w (E[w w'] = Qc delta(t)), z = H x + v (E[v v'] = R).
    ``predict(dt, segments)`` integrates exactly with piecewise-constant input segments
    [(duration, u), ...] (their durations must sum to dt; None means u = 0).

    Discretisation over an interval dt in the eigenbasis A = W diag(l) W^-1 (computed once per
    model, i.e. once per strain rate; the matrix exponentials of the augmented and Van Loan
    matrices, three per frame, were ~10 % of the main job):

        Phi = W diag(exp(l dt)) W^-1,      Gam = W diag(expm1(l dt) / l) W^-1 B,
        Qd  = W [ (W^-1 Qc W^-H)_ij expm1((l_i + conj l_j) dt) / (l_i + conj l_j) ] W^H,

    (the ratios are dt where the denominator is 0).  The same integrals as ``zoh`` and
    ``van_loan``, exact up to round-off times cond(W); a model whose eigenvector matrix is
    ill-conditioned (cond_1(W) = |W|_1 |W^-1|_1 > ``MODAL_COND_MAX``, e.g. a critically damped
    stage, which is not diagonalisable) is discretised by those matrix exponentials instead.
    A block-triangular A (the tracker's models: the saddle row on top of the lag chain and the
    offset) gets its eigenbasis in closed form from the chain's, which does not depend on e
    (:func:`_block_triangular_basis`); other models by ``numpy.linalg.eig``.
    (Phi, Gam) and Qd are kept apart: the input segments need only the first, the covariance
    only the whole interval's Qd.

    A scalar measurement of one state (H a unit row, the tracker's case) is filtered on Python
    floats (the models are 2-6 states, where numpy's per-call cost is most of the work): nu =
    z - x_i, S = P_ii + R, K = P[:, i] / S, the Joseph form as (I - K e_i') P (I - K e_i')' +
    K R K' element by element; predict and the input segments as the same sums.  The same
    arithmetic as the matrix products up to the order of the additions (round-off).
    """

    def __init__(self, A, B, Qc, H, R, x0, P0):
        self.use_model(DiscreteModel(A, B, Qc))
        self.H = np.atleast_2d(np.asarray(H, float))
        self.R = np.atleast_2d(np.asarray(R, float))
        self.x = x0
        self.P = P0
        n = len(self._x)
        self._eye = np.eye(n)
        unit = self.H.shape[0] == 1 and np.count_nonzero(self.H) == 1 and self.H.max() == 1.0
        self._i = int(np.argmax(self.H[0])) if unit else None      # the measured state
        self._r = float(self.R[0, 0])

    # the state and covariance are kept as Python floats (lists); read and set as arrays
    @property
    def x(self) -> np.ndarray:
        return np.array(self._x)

    @x.setter
    def x(self, value):
        self._x = np.asarray(value, float).ravel().tolist()

    @property
    def P(self) -> np.ndarray:
        return np.array(self._P)

    @P.setter
    def P(self, value):
        self._P = np.asarray(value, float).tolist()

    def estimate(self, i: int) -> float:
        """x_i."""
        return self._x[i]

    def variance(self, i: int) -> float:
        """P_ii."""
        return self._P[i][i]

    def use_model(self, model: "DiscreteModel"):
        """Switch to ``model``, keeping the discretisations it already holds."""
        self.model = model

    # the model's continuous matrices (read from it: an interpolated model forms A, Qc on demand)
    A = property(lambda self: self.model.A)
    B = property(lambda self: self.model.B)
    Qc = property(lambda self: self.model.Qc)

    def _modal_basis(self):
        """The model's eigenbasis (:meth:`DiscreteModel._modal_basis`)."""
        return self.model._modal_basis()

    def _disc(self, dt):
        """(Phi, Qd, Gam) over dt as arrays."""
        Phi, _, Gam = self.model._transition(dt)
        return np.array(Phi), np.array(self.model._noise(dt)), np.array(Gam)

    def propagate(self, x, segments) -> list:
        """x after the held-input segments [(duration, u), ...] of dx/dt = A x + B u (exact,
        with the cached discretisations), as a list of floats."""
        x = [float(v) for v in x]
        for dur, u in segments:
            if dur > 0.0:
                Phi, gam, _ = self.model._transition(dur)
                x = [_dot(row, x) + g * u for row, g in zip(Phi, gam)]
        return x

    def predict(self, dt: float, segments: Sequence[tuple[float, float]] | None = None):
        if dt <= 0.0:
            return
        if self._i is not None and self.model.B.shape[1] == 1:
            return self._predict_scalar(dt, segments)
        Phi = np.array(self.model._transition(dt)[0])
        x_new = Phi @ self.x
        if segments and self.model.driven:
            t_left = dt
            for dur, u in segments:       # exact: x(dt) = Phi x + sum Phi(t_left - dur..) Gam u
                if dur <= 0.0:
                    continue
                t_left -= dur
                Gam = np.array(self.model._transition(dur)[2])
                Phi_rest = np.array(self.model._transition(t_left)[0]) if t_left > 1e-15 else self._eye
                x_new = x_new + Phi_rest @ (Gam @ np.atleast_1d(u))
        self.x = x_new
        P = Phi @ self.P @ Phi.T + np.array(self.model._noise(dt))
        self.P = 0.5 * (P + P.T)

    def _predict_scalar(self, dt, segments):
        """predict on Python floats (one input; class docstring)."""
        Phi = self.model._transition(dt)[0]
        x = self._x
        x_new = [_dot(row, x) for row in Phi]
        if segments and self.model.driven:
            t_left = dt
            for dur, u in segments:
                if dur <= 0.0:
                    continue
                t_left -= dur
                g = [v * u for v in self.model._transition(dur)[1]]
                if t_left > 1e-15:
                    g = [_dot(row, g) for row in self.model._transition(t_left)[0]]
                x_new = [a + b for a, b in zip(x_new, g)]
        self._x = x_new
        Qd = self.model._noise(dt)
        cols = list(zip(*self._P))
        M = [[_dot(row, col) for col in cols] for row in Phi]              # Phi P
        Pn = [[_dot(mrow, prow) + q for prow, q in zip(Phi, qrow)] for mrow, qrow in zip(M, Qd)]
        n = len(x_new)
        for j in range(n):                 # 0.5 (P + P')
            rj = Pn[j]
            for k in range(j):
                rj[k] = Pn[k][j] = 0.5 * (rj[k] + Pn[k][j])
        self._P = Pn

    def innovation(self, z):
        if self._i is not None:
            i = self._i
            return np.array([float(z[0]) - self._x[i]]), np.array([[self._P[i][i] + self._r]])
        nu = np.atleast_1d(z) - self.H @ self.x
        S = self.H @ self.P @ self.H.T + self.R
        return nu, S

    def nis(self, z) -> float:
        """nu' S^-1 nu of the measurement z."""
        if self._i is not None:
            i = self._i
            nu = float(z[0]) - self._x[i]
            return nu * (nu / (self._P[i][i] + self._r))
        nu, S = self.innovation(z)
        return float(nu @ np.linalg.solve(S, nu))

    def update(self, z):
        if self._i is not None:
            return self._update_scalar(float(z[0]))
        nu, S = self.innovation(z)
        K = self.P @ self.H.T @ np.linalg.inv(S)
        self.x = self.x + K @ nu
        IKH = self._eye - K @ self.H
        self.P = IKH @ self.P @ IKH.T + K @ self.R @ K.T      # Joseph form
        return nu, S

    def _update_scalar(self, z):
        """update for a unit-row H on Python floats (class docstring)."""
        i, r, P = self._i, self._r, self._P
        nu = z - self._x[i]
        S = P[i][i] + r
        inv_S = 1.0 / S
        K = [row[i] * inv_S for row in P]
        self._x = [xj + kj * nu for xj, kj in zip(self._x, K)]
        Pi = P[i]
        M = [[pjk - kj * pik for pjk, pik in zip(row, Pi)] for row, kj in zip(P, K)]   # (I - K e_i') P
        self._P = [[ml - mrow[i] * kl + kj * r * kl for ml, kl in zip(mrow, K)] for mrow, kj in zip(M, K)]
        return np.array([nu]), np.array([[S]])


def _dot(a, b) -> float:
    """sum_k a_k b_k of two sequences of numbers (left to right on Python 3.11; 3.12's sum()
    compensates: a different round-off)."""
    return sum(map(mul, a, b))


def plain_x_model(e: float, q_position: float, q_xs: float):
    """(A, B, Qc) of (x, xs): the saddle with the stagnation point a random walk."""
    A = np.array([[e, -e], [0.0, 0.0]])
    return A, np.zeros((2, 1)), np.diag([q_position, q_xs])


def plain_y_model(e: float, q_position: float, q_ys: float):
    A = np.array([[-e, e], [0.0, 0.0]])
    return A, np.zeros((2, 1)), np.diag([q_position, q_ys])


@dataclass
class TrackerConfig:
    sigma_meas: float = 0.3e-6        # centroid noise [m]
    q_position: float = 1e-12         # [m^2/s]
    q_xs: float = 1e-11               # stagnation point random walk [m^2/s]
    xs_sigma0: float = 20e-6          # prior sigma of xs, ys at initiation [m]
    gate: float = 13.8                # chi2(2 dof) 99.9 %
    n_confirm: int = 3
    max_misses: int = 5
    sigma_lost: float = 15e-6         # [m]
    fov_half_x: float = 512 * 0.62e-6 / 2   # 40x objective, 512 px of 0.62 um (thesis 4.4)
    fov_half_y: float = 480 * 0.62e-6 / 2
    acquire_half_y: float = np.inf    # start a track only within this |y| [m]
    reacquire_y: bool = True          # restart the y axis when only y fails the gate


class SaddleTracker:
    """Associates centroid measurements across frames and filters them (see module doc).

    ``x_model(e) -> (A, B, Qc)`` and ``x_init(x_meas) -> (x0, P0)`` define the x-axis
    filter (default: the plain saddle (x, xs)); the y axis is always (y, ys).
    """

    E_QUANTUM = 1e-3        # step of ln e of the models' grid (module docstring)
    NODE_STEP = 8           # grid steps between exact models (interpolated in between)
    LINEAR_TOL = 1e-4       # A, B, Qc this close to linear in ln e between the nodes, else exact (_linear_between)
    MAX_MODELS = 4096       # grid points kept before the store restarts (a factor 60 in e, point by point)

    def __init__(self, config: TrackerConfig | None = None,
                 x_model: Callable | None = None, x_init: Callable | None = None):
        self.cfg = config or TrackerConfig()
        c = self.cfg
        self._x_model = x_model or (lambda e: plain_x_model(e, c.q_position, c.q_xs))
        self._x_init = x_init or (lambda xm: (np.array([xm, 0.0]),
                                              np.diag([c.sigma_meas ** 2, c.xs_sigma0 ** 2])))
        self._models: dict = {}       # e_q -> (x model, y model)
        self._intervals: dict = {}    # node index k0 -> (node k0's models, node k0 + NODE_STEP's) or None
        self.reset()

    def quantised(self, e: float) -> float:
        """e on the models' grid (e <= 0 is kept as it is)."""
        return math.exp(self.E_QUANTUM * round(math.log(e) / self.E_QUANTUM)) if e > 0.0 else e

    def forget_models(self) -> None:
        """Drop the cached axis models (their x model was built with a plant gain that changed)."""
        self._models.clear()
        self._intervals.clear()

    def _models_at(self, e: float) -> tuple[DiscreteModel, DiscreteModel]:
        """The (x, y) axis models at the grid point of e, built on the first visit: exact at the
        nodes (every ``NODE_STEP``-th grid point) and in node intervals where the continuous
        models are not linear in ln e, otherwise interpolated between the nodes (module docstring)."""
        if not e > 0.0:
            return self._store(e, self._exact(*self._continuous(e)))
        k = round(math.log(e) / self.E_QUANTUM)
        e_q = math.exp(self.E_QUANTUM * k)
        hit = self._models.get(e_q)
        if hit is None:
            k0 = k - k % self.NODE_STEP
            nodes = self._interval(k0) if k != k0 else None
            if nodes is None:
                hit = self._exact(*self._continuous(e_q))
            else:
                w = (k - k0) / self.NODE_STEP
                hit = tuple(InterpolatedModel(a, b, w) for a, b in zip(*nodes))
            self._store(e_q, hit)
        return hit

    def _interval(self, k0: int):
        """(the x and y models at node k0, at node k0 + NODE_STEP), or None when the continuous
        models at the interval's midpoint are not within ``_linear_between`` of the nodes'
        mean (a jump or a kink inside: the grid points there are built exactly)."""
        if k0 not in self._intervals:
            n = self.NODE_STEP
            lo, hi = (self._models_at(math.exp(self.E_QUANTUM * j)) for j in (k0, k0 + n))
            mid = self._continuous(math.exp(self.E_QUANTUM * (k0 + 0.5 * n)))
            linear = all(_linear_between(M, getattr(a, name), getattr(b, name), 0.5, self.LINEAR_TOL, n)
                         for xy, a, b in zip(mid, lo, hi) for M, name in zip(xy, ("A", "B", "Qc")))
            self._intervals[k0] = (lo, hi) if linear else None
        return self._intervals[k0]

    def _continuous(self, e: float) -> tuple:
        """(A, B, Qc) of the x and the y axis at e."""
        c = self.cfg
        return self._x_model(e), plain_y_model(e, c.q_position, c.q_xs)

    @staticmethod
    def _exact(x, y) -> tuple[DiscreteModel, DiscreteModel]:
        return DiscreteModel(*x), DiscreteModel(*y)

    def _store(self, e_q, models):
        if len(self._models) >= self.MAX_MODELS:
            self.forget_models()
        self._models[e_q] = models
        return models

    def reset(self):
        self.kx: LinearKalman | None = None
        self.ky: LinearKalman | None = None
        self.t = None           # time of the estimate
        self.e = None
        self.hits = 0
        self.misses = 0
        self.lost = False
        self.reason = LossReason.NONE
        self.last_nis = 0.0
        self.y_restarts = 0     # y axis re-started on an arrival the saddle does not describe
        self._coast = None      # (x covariance at the last update, [(x model, dt) coasted since])

    # ---- state ---------------------------------------------------------------------
    @property
    def active(self) -> bool:
        return self.kx is not None and not self.lost

    @property
    def confirmed(self) -> bool:
        return self.active and self.hits >= self.cfg.n_confirm

    @property
    def position(self) -> tuple[float, float]:
        return self.kx.estimate(0), self.ky.estimate(0)

    @property
    def position_sigma(self) -> float:
        return math.sqrt(max(self.kx.variance(0), self.ky.variance(0)))

    # ---- one frame -----------------------------------------------------------------
    def _start_y(self, y_meas, e):
        """The y axis from one measurement: y = y_meas, ys = 0 with prior sigma xs_sigma0."""
        c = self.cfg
        my = self._models_at(e)[1]
        self.ky = LinearKalman(my.A, my.B, my.Qc, [[1.0, 0.0]], [[c.sigma_meas ** 2]], [y_meas, 0.0],
                               np.diag([c.sigma_meas ** 2, c.xs_sigma0 ** 2]))
        self.ky.use_model(my)

    def _set_rate(self, e):
        if e != self.e and (self.e is None or self.quantised(e) != self.quantised(self.e)):
            mx, my = self._models_at(e)
            self.kx.use_model(mx)
            self.ky.use_model(my)
        self.e = e

    def predict_to(self, t: float, strain_rate: float, segments=None):
        """Coast the estimate to time ``t`` (no measurement)."""
        if self.kx is None or self.t is None or t <= self.t:
            return
        self._set_rate(strain_rate)
        dt = t - self.t
        self.kx.predict(dt, segments)
        self.ky.predict(dt)
        self.t = t

    def step(self, t_meas: float, found: bool, x_meas: float, y_meas: float,
             strain_rate: float, segments=None) -> bool:
        """Process one frame taken at ``t_meas``; returns True if a measurement was used."""
        c = self.cfg
        if self.lost:
            return False
        if self.kx is None:
            if not found or abs(y_meas) > c.acquire_half_y:
                return False
            x0, P0 = self._x_init(x_meas)
            mx = self._models_at(strain_rate)[0]
            self.kx = LinearKalman(mx.A, mx.B, mx.Qc, [[1.0] + [0.0] * (len(x0) - 1)],
                                   [[c.sigma_meas ** 2]], x0, P0)
            self.kx.use_model(mx)
            self._start_y(y_meas, strain_rate)
            self.e, self.t, self.hits, self.misses = strain_rate, t_meas, 1, 0
            return True
        P_last, t_last = self.kx._P, self.t
        self.predict_to(t_meas, strain_rate, segments)
        used = False
        if found:
            nis_x = self.kx.nis([x_meas])
            nis = nis_x + self.ky.nis([y_meas])
            self.last_nis = nis
            if nis <= c.gate:
                self.kx.update([x_meas])
                self.ky.update([y_meas])
                used = True
            elif c.reacquire_y and nis_x <= c.gate:
                # x agrees, y does not: the y model (a saddle) failed on the arrival; restart y
                self.kx.update([x_meas])
                self._start_y(y_meas, self.e)
                self.y_restarts += 1
                used = True
        if used:
            self.hits += 1
            self.misses = 0
            self._coast = None
        else:
            self.misses += 1
            if self._coast is None:
                self._coast = (P_last, [])
            self._coast[1].append((self.kx.model, self.t - t_last))
        self._check_lost()
        return used

    def _physical_sigma(self) -> float:
        """The position sigma for the loss test (module docstring): the x covariance at the
        last update coasted with the physical intensities, and the y axis's own (its model has
        them).  Only asked when the filter's own sigma exceeds ``sigma_lost``."""
        if self._coast is None:
            return self.position_sigma
        c = self.cfg
        P, steps = np.array(self._coast[0]), self._coast[1]
        for model, dt in steps:
            Qc = model.Qc.copy()
            Qc[0, 0], Qc[-1, -1] = c.q_position, c.q_xs
            Phi, Qd = van_loan(model.A, Qc, dt)
            P = Phi @ P @ Phi.T + Qd
        return math.sqrt(max(P[0, 0], self.ky.variance(0)))

    def _check_lost(self):
        c = self.cfg
        x, y = self.position
        if self.misses > c.max_misses:
            self.reason = LossReason.MISSED_FRAMES
        elif abs(x) > c.fov_half_x or abs(y) > c.fov_half_y:
            self.reason = LossReason.FIELD_OF_VIEW
        elif self.position_sigma > c.sigma_lost and self._physical_sigma() > c.sigma_lost:
            self.reason = LossReason.COVARIANCE
        else:
            return
        self.lost = True

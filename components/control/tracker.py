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

Tabulated in blocks.  Every grid point's models are exact (no interpolation in e).  They are
discretised a block of ``BLOCK`` = 64 consecutive grid points (6.4 % of e) at a time, with the
block's first visit: the x and y models are block-triangular (the saddle row on top of the lag
chain and the offset, which do not depend on e), so Phi, Gam and Qd of all 64 points over an
interval dt are the closed forms of :class:`ModelBlock` evaluated as stacked numpy arrays, once
per block and dt (a frame's intervals take three values), and a grid point reads its rows
(:class:`TabulatedModel`).  A replay of the main job's recorded controller inputs visits 355 grid points
in 14 blocks (rebuilt at the 4 changes of the gap G follows); a block is built wherever e goes (any
e > 0: there is no planned range to leave).  Until session 13 only every 8th
grid point was exact and the points between were interpolated linearly in ln e (a remainder of
~1e-5 of D at e T = 1), each exact point discretised on its own (issue 14, s14-c).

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


class TabulatedModel(DiscreteModel):
    """The model at grid point ``i`` of a :class:`ModelBlock`: its continuous matrices are the
    block's row i, its discretisations are read from the block's batched ones (computed for
    the whole block at the first interval dt any of its points asks for)."""

    def __init__(self, block: "ModelBlock", i: int):
        # DiscreteModel's attributes, the matrices as views of the block's rows
        self.A, self.B, self.Qc = block.A[i], block.B[i], block.Qc[i]
        self.driven = block.driven[i]
        self.modal = None
        self.block = None
        self.transition: dict = {}
        self.noise: dict = {}
        self.table = (block, i)

    def _transition_now(self, dt):
        block, i = self.table
        Phi, Gam = block.transition(dt)
        G = Gam[i].tolist()
        return Phi[i].tolist(), [row[0] for row in G], G

    def _noise_now(self, dt):
        block, i = self.table
        return block.noise(dt)[i].tolist()


class ModelBlock:
    """The exact discretisations of N models of the block-triangular form
    A = [[a, r'], [0, A2]], B = [[b_0'], [B2]] that share their tail (A2, B2) (the tracker's
    axis models at N consecutive grid points of e: the saddle row varies with e, the lag chain
    and the offset do not), batched over the N models (numpy arrays of shape (N, ...)).

    The formulas are :meth:`DiscreteModel._block_transition` and ``_block_noise`` evaluated for
    all N models at once: with the tail's eigenbasis A2 = V diag(l) V^-1 (once per tail,
    :class:`_Tail`), per model s_j = r'V_j / (l_j - a), W = [[1, s'], [0, V]],
    W^-1 = [[1, -s'V^-1], [0, V^-1]] and, over dt,

        Phi_00 = exp(a dt),  Phi_0k = sum_j s_j (exp(l_j dt) - exp(a dt)) (V^-1)_jk,
        Gam_0  = phi(a) b_0 + sum_j s_j (phi(l_j) - phi(a)) (V^-1 B2)_j,   phi(l) = expm1(l dt) / l,
        Qd     = W [ (W^-1 Qc W^-H)_ij phi(l_i + conj l_j) ] W^H,

    the lower rows being the tail's (Phi_2, Gam_2 shared, Qd_2 from each model's Qc).  Exact (the
    same integrals as ``zoh`` and ``van_loan``) up to round-off times cond(W): ``build`` returns
    None (the caller builds the models one by one, :class:`DiscreteModel`) when the models are
    not of this form, do not share the tail, the tail is not diagonalisable, some l_j = a or
    cond_1(W) exceeds ``DiscreteModel.MODAL_COND_MAX``.  Hand-written because numpy has no
    batched structured matrix exponential; ``scipy.linalg.expm`` on the stacked augmented
    matrices gives the same (the tests) at ~30x the cost."""

    def __init__(self, A, B, Qc, tail: "_Tail", s):
        self.A, self.B, self.Qc = A, B, Qc
        self.driven = B.any(axis=(1, 2)).tolist()
        self.a = A[:, 0, 0]
        self.lam = np.array(tail.lam, complex)
        self.V, self.Vi = np.array(tail.V, complex), np.array(tail.Vi, complex)
        self.ViB = np.array(tail.ViB, complex)
        self.tail, self.s = tail, s
        self.Wi0 = np.concatenate([np.ones((len(s), 1), complex), -(s @ self.Vi)], axis=1)
        self.Qm2 = self.Vi @ Qc[:, 1:, 1:] @ self.Vi.conj().T          # V^-1 Qc_2 V^-H per model
        self._steps: dict = {}
        self._noises: dict = {}

    @classmethod
    def build(cls, A, B, Qc):
        """The block of the stacked models (A, B, Qc), or None (class docstring)."""
        A, B, Qc = (np.asarray(M, float) for M in (A, B, Qc))
        if A.shape[1] < 2 or A[:, 1:, 0].any() or (A[:, 1:, 1:] != A[:1, 1:, 1:]).any() \
                or (B[:, 1:] != B[:1, 1:]).any():
            return None
        tail = _tail(A[0, 1:, 1:].tolist(), B[0, 1:].tolist())
        if tail is False:
            return None
        lam, V, Vi = (np.array(m, complex) for m in (tail.lam, tail.V, tail.Vi))
        a = A[:, 0, 0]
        if (lam[None, :] == a[:, None]).any():
            return None
        s = (A[:, 0, 1:] @ V) / (lam[None, :] - a[:, None])
        sVi = s @ Vi
        cond = (np.maximum(1.0, (np.abs(s) + np.abs(V).sum(axis=0)).max(axis=1))
                * np.maximum(1.0, (np.abs(sVi) + np.abs(Vi).sum(axis=0)).max(axis=1)))
        if not (cond <= DiscreteModel.MODAL_COND_MAX).all():
            return None
        return cls(A, B, Qc, tail, s)

    def models(self) -> list:
        """The N models as :class:`TabulatedModel` s."""
        return [TabulatedModel(self, i) for i in range(len(self.a))]

    def transition(self, dt: float) -> tuple:
        """(Phi, Gam) of every model over dt, shapes (N, n, n) and (N, n, p), cached on dt to 1e-12 s."""
        key = round(dt, 12)
        hit = self._steps.get(key)
        if hit is None:
            Phi2, Gam2, ex2, ph2 = self.tail.transition(dt)
            ea, pa = np.exp(self.a * dt), _phi1_array(self.a.astype(complex), dt).real
            N, n, p = self.B.shape
            Phi = np.zeros((N, n, n))
            Phi[:, 0, 0] = ea
            Phi[:, 0, 1:] = ((self.s * (np.array(ex2) - ea[:, None])) @ self.Vi).real
            Phi[:, 1:, 1:] = np.array(Phi2)
            Gam = np.empty((N, n, p))
            Gam[:, 0, :] = (pa[:, None] * self.B[:, 0, :] + (self.s * (np.array(ph2) - pa[:, None])) @ self.ViB).real
            Gam[:, 1:, :] = np.array(Gam2)
            hit = self._steps[key] = (Phi, Gam)
        return hit

    def noise(self, dt: float) -> np.ndarray:
        """Qd of every model over dt, shape (N, n, n), cached on dt to 1e-12 s."""
        key = round(dt, 12)
        hit = self._noises.get(key)
        if hit is None:
            lam, V, Vi, s, Wi0 = self.lam, self.V, self.Vi, self.s, self.Wi0
            a = self.a.astype(complex)
            F2 = self.Qm2 * _phi1_array(lam[:, None] + lam.conj()[None, :], dt)[None]
            Q2 = (V @ F2 @ V.conj().T).real
            q = np.einsum("nk,nkl->nl", Wi0, self.Qc)                    # (W^-1 Qc)_0
            m00 = np.einsum("nk,nk->n", q, Wi0.conj())
            m0 = q[:, 1:] @ Vi.conj().T                                  # Qm_0j
            F00 = m00 * _phi1_array(2.0 * a, dt)
            F0 = m0 * _phi1_array(a[:, None] + lam.conj()[None, :], dt)
            Fc = m0.conj() * _phi1_array(lam[None, :] + a[:, None], dt)
            r0 = F00 + (s * Fc).sum(axis=1)
            rt = F0 + np.einsum("nj,njp->np", s, F2)
            N, n = len(a), self.A.shape[1]
            Qd = np.empty((N, n, n))
            Qd[:, 0, 0] = (r0 + (rt * s.conj()).sum(axis=1)).real
            Qd[:, 0, 1:] = Qd[:, 1:, 0] = (rt @ V.conj().T).real
            Qd[:, 1:, 1:] = 0.5 * (Q2 + Q2.transpose(0, 2, 1))
            hit = self._noises[key] = Qd
        return hit


def _phi1_array(z: np.ndarray, dt: float) -> np.ndarray:
    """:func:`_phi1` elementwise on a complex array: expm1(z dt) / z, dt where z == 0."""
    z = np.asarray(z, complex)
    x, y = z.real * dt, z.imag * dt
    num = np.where(y == 0.0, np.expm1(x) + 0j,
                   (np.expm1(x) * np.cos(y) - 2.0 * np.sin(0.5 * y) ** 2) + 1j * (np.exp(x) * np.sin(y)))
    zero = z == 0
    return np.where(zero, dt + 0j, num / np.where(zero, 1.0, z))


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

    # the model's continuous matrices (read from it: a tabulated model's are rows of its block's)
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


def plain_y_models(es: np.ndarray, q_position: float, q_ys: float):
    """:func:`plain_y_model` stacked over the strain rates ``es`` (shapes (N, 2, 2), (N, 2, 1), (N, 2, 2))."""
    N = len(es)
    A = np.zeros((N, 2, 2))
    A[:, 0, 0], A[:, 0, 1] = -es, es
    return A, np.zeros((N, 2, 1)), np.broadcast_to(np.diag([q_position, q_ys]), (N, 2, 2)).copy()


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
    filter (default: the plain saddle (x, xs)); the y axis is always (y, ys).  ``x_models(es)
    -> (A, B, Qc)`` stacked over an array of strain rates, if given, is the same model for a
    block of grid points at once (default: ``x_model`` stacked point by point).
    """

    E_QUANTUM = 1e-3        # step of ln e of the models' grid (module docstring)
    BLOCK = 64              # grid points whose models are discretised together (ModelBlock)
    MAX_MODELS = 4096       # grid points kept before the store restarts (a factor 60 in e, point by point)

    def __init__(self, config: TrackerConfig | None = None,
                 x_model: Callable | None = None, x_init: Callable | None = None,
                 x_models: Callable | None = None):
        self.cfg = config or TrackerConfig()
        c = self.cfg
        self._x_model = x_model or (lambda e: plain_x_model(e, c.q_position, c.q_xs))
        self._x_models = x_models or (lambda es: tuple(np.stack(M) for M in zip(*map(self._x_model, es))))
        self._x_init = x_init or (lambda xm: (np.array([xm, 0.0]),
                                              np.diag([c.sigma_meas ** 2, c.xs_sigma0 ** 2])))
        self._models: dict = {}       # e_q -> (x model, y model), the grid points visited
        self._blocks: dict = {}       # block index -> (x ModelBlock, y ModelBlock), None where not tabulated
        self.reset()

    def quantised(self, e: float) -> float:
        """e on the models' grid (e <= 0 is kept as it is)."""
        return math.exp(self.E_QUANTUM * round(math.log(e) / self.E_QUANTUM)) if e > 0.0 else e

    def forget_models(self) -> None:
        """Drop the cached axis models (their x model was built with a plant gain that changed)."""
        self._models.clear()
        self._blocks.clear()

    def _models_at(self, e: float) -> tuple[DiscreteModel, DiscreteModel]:
        """The (x, y) axis models at the grid point of e, exact, built on the first visit: read
        from the tables of its block of ``BLOCK`` grid points (:class:`ModelBlock`, built with
        the block's first visit), one by one where a block's models are not of that form."""
        if not e > 0.0:
            return self._store(e, self._exact(*self._continuous(e)))
        k = round(math.log(e) / self.E_QUANTUM)
        e_q = math.exp(self.E_QUANTUM * k)
        hit = self._models.get(e_q)
        if hit is None:
            b, i = divmod(k, self.BLOCK)
            blocks = self._blocks.get(b, False)
            if blocks is False:
                blocks = self._blocks[b] = self._block(b)
            if blocks is None:
                hit = self._exact(*self._continuous(e_q))
            else:
                hit = (TabulatedModel(blocks[0], i), TabulatedModel(blocks[1], i))
            self._store(e_q, hit)
        return hit

    def _block(self, b: int):
        """(x ModelBlock, y ModelBlock) of the grid points b BLOCK .. (b + 1) BLOCK - 1, or None
        when either axis's models are not of the tabulated form (ModelBlock.build)."""
        Q = self.E_QUANTUM
        es = np.array([math.exp(Q * k) for k in range(b * self.BLOCK, (b + 1) * self.BLOCK)])
        c = self.cfg
        x = ModelBlock.build(*self._x_models(es))
        y = ModelBlock.build(*plain_y_models(es, c.q_position, c.q_xs)) if x is not None else None
        return None if y is None else (x, y)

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

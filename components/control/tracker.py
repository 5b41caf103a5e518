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
  of view (half-widths ``fov_half_x``, ``fov_half_y`` about the centre).
The tracker does not fail: it reports (``lost``, ``reason``).
"""
from __future__ import annotations

import math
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
    interval, filled in by :class:`LinearKalman` on first use."""

    def __init__(self, A, B, Qc):
        self.A = np.asarray(A, float)
        self.B = np.asarray(B, float).reshape(self.A.shape[0], -1)
        self.Qc = np.asarray(Qc, float)
        self.driven = bool(np.any(self.B))
        self.modal = None            # (eigenbasis tuple) or False: see LinearKalman._modal_basis
        self.transition: dict = {}   # round(dt, 12) -> (Phi, Gam)
        self.noise: dict = {}        # round(dt, 12) -> Qd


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
    (Phi, Gam) and Qd are kept apart: the input segments need only the first, the covariance
    only the whole interval's Qd.

    A scalar measurement of one state (H a unit row, the tracker's case) takes the same
    arithmetic without the matrix products that only pick the state out: nu = z - x_i,
    S = P_ii + R, K = P[:, i] / S (the products with the unit row are exact).
    """

    MODAL_COND_MAX = 1e6

    def __init__(self, A, B, Qc, H, R, x0, P0):
        self.use_model(DiscreteModel(A, B, Qc))
        self.H = np.atleast_2d(np.asarray(H, float))
        self.R = np.atleast_2d(np.asarray(R, float))
        self.x = np.asarray(x0, float).copy()
        self.P = np.asarray(P0, float).copy()
        n = len(self.x)
        self._eye = np.eye(n)
        unit = self.H.shape[0] == 1 and np.count_nonzero(self.H) == 1 and self.H.max() == 1.0
        self._i = int(np.argmax(self.H[0])) if unit else None      # the measured state

    def use_model(self, model: "DiscreteModel"):
        """Switch to ``model``, keeping the discretisations it already holds."""
        self.model = model
        self.A, self.B, self.Qc = model.A, model.B, model.Qc

    def _modal_basis(self):
        """(l, W, W^-1 B, W^-1 Qc W^-H, W^H) of A, or False when W is ill-conditioned."""
        m = self.model
        if m.modal is None:
            lam, W = np.linalg.eig(self.A)
            if not np.all(np.isfinite(W)):
                m.modal = False
            else:
                try:
                    Wi = np.linalg.inv(W)
                except np.linalg.LinAlgError:
                    Wi = None
                if Wi is None or np.abs(W).sum(0).max() * np.abs(Wi).sum(0).max() > self.MODAL_COND_MAX:
                    m.modal = False
                else:
                    m.modal = (lam, W, Wi @ self.B, Wi @ self.Qc @ Wi.conj().T, W.conj().T, Wi)
        return m.modal

    @staticmethod
    def _phi1(z, dt):
        """expm1(z dt) / z, dt where z == 0."""
        zero = z == 0
        safe = np.where(zero, 1.0, z)
        return np.where(zero, dt, np.expm1(safe * dt) / safe)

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
        """(Phi, Gam) over dt, cached per model."""
        return self._cached(self.model.transition, dt, self._transition_now)

    def _transition_now(self, dt):
        basis = self._modal_basis()
        if not basis:
            return zoh(self.A, self.B, dt)
        lam, W, WiB, _, _, Wi = basis
        return ((W * np.exp(lam * dt)) @ Wi).real, (W @ (self._phi1(lam, dt)[:, None] * WiB)).real

    def _noise(self, dt):
        """Qd over dt, cached per model."""
        return self._cached(self.model.noise, dt, self._noise_now)

    def _noise_now(self, dt):
        basis = self._modal_basis()
        if not basis:
            return van_loan(self.A, self.Qc, dt)[1]
        lam, W, _, Qm, WH, _ = basis
        Qd = (W @ (Qm * self._phi1(lam[:, None] + lam.conj()[None, :], dt)) @ WH).real
        return 0.5 * (Qd + Qd.T)

    def _disc(self, dt):
        """(Phi, Qd, Gam) over dt."""
        Phi, Gam = self._transition(dt)
        return Phi, self._noise(dt), Gam

    def propagate(self, x, segments) -> np.ndarray:
        """x after the held-input segments [(duration, u), ...] of dx/dt = A x + B u (exact,
        with the cached discretisations)."""
        x = np.asarray(x, float)
        for dur, u in segments:
            if dur > 0.0:
                Phi, Gam = self._transition(dur)
                x = Phi @ x + Gam[:, 0] * u
        return x

    def predict(self, dt: float, segments: Sequence[tuple[float, float]] | None = None):
        if dt <= 0.0:
            return
        Phi = self._transition(dt)[0]
        x_new = Phi @ self.x
        if segments and self.model.driven:
            t_left = dt
            for dur, u in segments:       # exact: x(dt) = Phi x + sum Phi(t_left - dur..) Gam u
                if dur <= 0.0:
                    continue
                t_left -= dur
                Gam = self._transition(dur)[1]
                Phi_rest = self._transition(t_left)[0] if t_left > 1e-15 else self._eye
                x_new = x_new + Phi_rest @ (Gam @ np.atleast_1d(u))
        self.x = x_new
        P = Phi @ self.P @ Phi.T + self._noise(dt)
        self.P = 0.5 * (P + P.T)

    def innovation(self, z):
        if self._i is not None:
            i = self._i
            return np.array([float(z[0]) - self.x[i]]), np.array([[self.P[i, i] + self.R[0, 0]]])
        nu = np.atleast_1d(z) - self.H @ self.x
        S = self.H @ self.P @ self.H.T + self.R
        return nu, S

    def nis(self, z) -> float:
        """nu' S^-1 nu of the measurement z."""
        nu, S = self.innovation(z)
        if self._i is not None:
            return float(nu[0] * (nu[0] / S[0, 0]))
        return float(nu @ np.linalg.solve(S, nu))

    def update(self, z):
        nu, S = self.innovation(z)
        if self._i is not None:
            K = (self.P[:, self._i] * (1.0 / S[0, 0]))[:, None]
        else:
            K = self.P @ self.H.T @ np.linalg.inv(S)
        self.x = self.x + K @ nu
        IKH = self._eye - K @ self.H
        self.P = IKH @ self.P @ IKH.T + K @ self.R @ K.T      # Joseph form
        return nu, S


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
    MAX_MODELS = 4096       # grid points kept before the store restarts (a factor 60 in e, point by point)

    def __init__(self, config: TrackerConfig | None = None,
                 x_model: Callable | None = None, x_init: Callable | None = None):
        self.cfg = config or TrackerConfig()
        c = self.cfg
        self._x_model = x_model or (lambda e: plain_x_model(e, c.q_position, c.q_xs))
        self._x_init = x_init or (lambda xm: (np.array([xm, 0.0]),
                                              np.diag([c.sigma_meas ** 2, c.xs_sigma0 ** 2])))
        self._models: dict = {}
        self.reset()

    def quantised(self, e: float) -> float:
        """e on the models' grid (e <= 0 is kept as it is)."""
        return math.exp(self.E_QUANTUM * round(math.log(e) / self.E_QUANTUM)) if e > 0.0 else e

    def _models_at(self, e: float) -> tuple[DiscreteModel, DiscreteModel]:
        """The (x, y) axis models at the grid point of e, built on the first visit."""
        e_q = self.quantised(e)
        hit = self._models.get(e_q)
        if hit is None:
            c = self.cfg
            hit = (DiscreteModel(*self._x_model(e_q)), DiscreteModel(*plain_y_model(e_q, c.q_position, c.q_xs)))
            if len(self._models) >= self.MAX_MODELS:
                self._models.clear()
            self._models[e_q] = hit
        return hit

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

    # ---- state ---------------------------------------------------------------------
    @property
    def active(self) -> bool:
        return self.kx is not None and not self.lost

    @property
    def confirmed(self) -> bool:
        return self.active and self.hits >= self.cfg.n_confirm

    @property
    def position(self) -> tuple[float, float]:
        return float(self.kx.x[0]), float(self.ky.x[0])

    @property
    def position_sigma(self) -> float:
        return float(np.sqrt(max(self.kx.P[0, 0], self.ky.P[0, 0])))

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
        else:
            self.misses += 1
        self._check_lost()
        return used

    def _check_lost(self):
        c = self.cfg
        x, y = self.position
        if self.misses > c.max_misses:
            self.reason = LossReason.MISSED_FRAMES
        elif abs(x) > c.fov_half_x or abs(y) > c.fov_half_y:
            self.reason = LossReason.FIELD_OF_VIEW
        elif self.position_sigma > c.sigma_lost:
            self.reason = LossReason.COVARIANCE
        else:
            return
        self.lost = True

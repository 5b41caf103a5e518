"""RODAS4: a linearly implicit (Rosenbrock) solver of order 4(3), L-stable and stiffly accurate.

One step of size h from (t0, y0), with J = dF/dy (t0, y0) and the time derivative
F_t = dF/dt (t0, y0) (forward difference), solves six linear systems with one LU of
W = I / (gamma h) - J (Hairer & Wanner, "Solving ODEs II", IV.7, the RODAS code's
transformed form; coefficients of RODAS, ibid. Table 7.2 / the RODAS source):

    W K_i = F(t0 + alpha_i h, y0 + sum_j<i a_ij K_j) + sum_j<i (c_ij / h) K_j + gamma_i h F_t
    y1 = y0 + sum_i m_i K_i,      error estimate K_6 (y1 minus the embedded order-3 solution)

No Newton iteration: one Jacobian, one LU, six right-hand sides and six triangular solves per
step, which is what makes a step cheap in Python (scipy's Radau: a Newton iteration on a
3-stage collocation system, a real and a complex LU whenever h changes).  The step is
controlled as in RODAS: h_new = h min(6, max(0.2, 0.9 err^-1/4)) with err the RMS norm of
K_6 / (atol + rtol max(|y0|, |y1|)), no increase right after a rejection.  Dense output
(event location): the cubic Hermite interpolant of (y0, F0) and (y1, F1), F1 the first stage
of the next step (order 3; exact for a quadratic trajectory).

The class follows scipy's ``OdeSolver`` protocol (``step``, ``dense_output``, ``t_bound``,
``h_abs``), so the hybrid master drives it as it drives Radau.  The Jacobian must be the
current one at every step (a Rosenbrock method's order relies on it): the master passes the
compiled block Jacobian.  cosim.masters.compiled_rodas runs the same step in C.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import DenseOutput, OdeSolver
from scipy.linalg.lapack import dgetrf, dgetrs

GAMMA = 0.25
ALPHA = np.array([0.0, 0.386, 0.21, 0.63, 1.0, 1.0])
GAMMA_I = np.array([0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0])
_A = [0.1544e1, 0.9466785280815826, 0.2557011698983284, 0.3314825187068521e1, 0.2896124015972201e1,
      0.9986419139977817, 0.1221224509226641e1, 0.6019134481288629e1, 0.1253708332932087e2,
      -0.6878860361058950]
_C = [-0.56688e1, -0.2430093356833875e1, -0.2063599157091915, -0.1073529058151375, -0.9594562251023355e1,
      -0.2047028614809616e2, 0.7496443313967647e1, -0.1024680431464352e2, -0.3399990352819905e2,
      0.1170890893206160e2, 0.8083246795921522e1, -0.7981132988064893e1, -0.3152159432874371e2,
      0.1631930543123136e2, -0.6058818238834054e1]


def _lower(values, s):
    """Row-wise strictly lower triangular s x s matrix from its entries."""
    M = np.zeros((s, s))
    k = 0
    for i in range(1, s):
        for j in range(i):
            M[i, j] = values[k]
            k += 1
    return M


A = _lower(_A + _A[6:10] + [1.0], 6)   # rows 5 and 6: the last stages are stiffly accurate
C = _lower(_C, 6)
M = np.array(_A[6:10] + [1.0, 1.0])
_STAGES = [(ALPHA[i], A[i, :i].copy(), C[i, :i].copy(), GAMMA_I[i]) for i in range(1, 6)]
ORDER_ESTIMATE = 4.0   # the error estimate is O(h^4)
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 6.0


class HermiteDense(DenseOutput):
    """Cubic Hermite interpolant on [t0, t1] of values y0, y1 and slopes f0, f1."""

    def __init__(self, t0, t1, y0, y1, f0, f1):
        super().__init__(t0, t1)
        self.y0, self.y1, self.f0, self.f1 = y0, y1, f0, f1

    def _call_impl(self, t):
        h = self.t - self.t_old
        x = (np.asarray(t) - self.t_old) / h
        if np.ndim(x):
            x = x[None, :]
            y0, y1, f0, f1 = (v[:, None] for v in (self.y0, self.y1, self.f0, self.f1))
        else:
            y0, y1, f0, f1 = self.y0, self.y1, self.f0, self.f1
        d, a, b = y1 - y0, h * f0, h * f1
        return y0 + x * (a + x * (3 * d - 2 * a - b + x * (a + b - 2 * d)))


class Rodas(OdeSolver):
    """RODAS4 (module docstring) with scipy's OdeSolver interface; ``time_derivative(t, y)``
    gives dF/dt exactly where it is known (else a forward difference)."""

    def __init__(self, fun, t0, y0, t_bound, jac, rtol=1e-3, atol=1e-6, first_step=None, time_derivative=None,
                 **_ignored):
        super().__init__(fun, t0, y0, t_bound, vectorized=False)
        self._f = fun      # unwrapped: the block's right-hand side returns a fresh float array
        self.jac, self.time_derivative = jac, time_derivative
        self.nlu = self.njev = 0
        self._diag = np.arange(self.n) * (self.n + 1)
        self.K = np.zeros((6, self.n))
        self._begin(rtol, atol, first_step)

    def reset(self, t0, y0, t_bound, rtol, atol, first_step=None) -> None:
        """Start again from (t0, y0) towards t_bound, as a new solver of the same system would
        (the master's restart at an event), keeping the object, its buffers and its counters."""
        self.t_old, self.t, self.y, self.t_bound = None, float(t0), np.array(y0, float), float(t_bound)
        self.direction = np.sign(t_bound - t0) if t_bound != t0 else 1
        self.status = "running"
        self._begin(rtol, atol, first_step)

    def _begin(self, rtol, atol, first_step) -> None:
        """F at the start, the tolerances and the first step (Hairer's d0 / d1 estimate unless given)."""
        self.rtol, self.atol = rtol, np.asarray(atol, float)
        self.f = self._f(self.t, self.y)
        if first_step is None:
            scale = self.atol + self.rtol * np.abs(self.y)
            d0, d1 = np.sqrt(np.mean((self.y / scale) ** 2)), np.sqrt(np.mean((self.f / scale) ** 2))
            first_step = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
        self.h_abs = min(float(first_step), abs(self.t_bound - self.t))
        self._rejected = False
        self._sol = None

    def lu(self, W):
        self.nlu += 1
        return dgetrf(W, overwrite_a=True)[:2]

    @staticmethod
    def solve_lu(LU, b):
        return dgetrs(LU[0], LU[1], b, overwrite_b=True)[0]

    def _step_impl(self):
        t, y, f0, fun, K = self.t, self.y, self.f, self._f, self.K
        J = self.jac(t, y)
        self.njev += 1
        if self.time_derivative is not None:
            f_t = self.time_derivative(t, y)
        else:
            eps = np.sqrt(np.finfo(float).eps) * max(abs(t), 1e-3)
            f_t = (fun(t + eps, y) - f0) / eps
        rejected_here = False
        h_abs = self.h_abs
        while True:
            h = min(h_abs, self.t_bound - t)
            if not t + h > t:
                return False, "step size does not advance time"
            W = -J
            W.flat[self._diag] += 1.0 / (GAMMA * h)
            LU = self.lu(W)
            K[0] = self.solve_lu(LU, f0 + (GAMMA_I[0] * h) * f_t)
            for i, (alpha, a, c, g) in enumerate(_STAGES, 1):
                Ki = K[:i]
                rhs = fun(t + alpha * h, y + a @ Ki)
                rhs += (c @ Ki) / h
                if g:
                    rhs += (g * h) * f_t
                K[i] = self.solve_lu(LU, rhs)
            y_new = y + M @ K
            e = K[5] / (self.atol + self.rtol * np.maximum(np.abs(y), np.abs(y_new)))
            err = max(np.sqrt(e @ e / self.n), 1e-10)
            factor = min(MAX_FACTOR, max(MIN_FACTOR, SAFETY * err ** (-1.0 / ORDER_ESTIMATE)))
            if err <= 1.0:
                break
            h_abs = h * factor
            rejected_here = True
        if rejected_here or self._rejected:
            factor = min(factor, 1.0)
        self._rejected = rejected_here
        t_new = t + h
        f_new = fun(t_new, y_new)
        self._sol = HermiteDense(t, t_new, y, y_new, f0, f_new)
        self.t_old, self.t, self.y, self.f = t, t_new, y_new, f_new
        self.h_abs = h * factor
        return True, None

    def _dense_output_impl(self):
        return self._sol

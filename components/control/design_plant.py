"""The linearised plant the tracker-controller works on: saddle flow + actuator lags + camera delay.

Physics (DESIGN.md section 4 "Chip"; thesis 4.3.6, 5.4.2)
---------------------------------------------------------
Near the centre of the cross slot the flow is planar extension about the stagnation point
(xs, ys) with strain rate e:

    dx/dt =  e (x - xs)          (outlet axis: a saddle, offsets grow like exp(e t))
    dy/dt = -e (y - ys)          (inlet axis: stable)

The stagnation point moves with the outlet flow imbalance, xs = W k_out (q_R - q_L)/(q_R + q_L)
(k_out from the 2D Stokes solution), and the imbalance is set by the two valve gaps (valve
resistance ~ 1/h^3, thesis eq. 4.10).  Around an operating point (bias command on both
valves) the controller's input is the differential command delta [V] (command_left = bias +
delta/2, command_right = bias - delta/2); linearised,

    xs = G a_last + b,           G = d xs / d delta  [m/V]   (the "plant gain")

where a_last is the output of a chain of first-order lags standing for the voice-coil valve
mechanics (tau_valve) and the hydraulic RC lag between valve and cross slot (tau_hydraulic):

    tau_valve     da_1/dt = delta - a_1
    tau_hydraulic da_2/dt = a_1 - a_2

(a lag with tau = 0 is dropped: xs follows delta instantly).  b is an unknown, slowly varying
offset of the stagnation point (inlet imbalance from the cell flow, thesis 5.2: "the
stagnation point is shifted to the channel with the least flow"), modelled as a random walk.

Sampling and delay
------------------
The controller runs at the camera frame period T.  The measurement available at t_k = k T is
the position at t_k - d (d = camera latency, exposure to availability).  The command computed
at t_k is held (ZOH) on [t_k, t_k + T).  Sampling the continuous state w at the exposure
instants t_k - d, with d = m T + d' (0 <= d' < T), gives exactly (Astrom & Wittenmark,
"Computer-Controlled Systems", sec. 2.3, systems with time delay):

    w_{k+1} = Phi w_k + Gamma_0 u_{k-m} + Gamma_1 u_{k-m-1},
    Phi = expm(A T), Gamma_0 = int_0^{T-d'} expm(A s) ds B,
    Gamma_1 = expm(A (T-d')) int_0^{d'} expm(A s) ds B,

and the delay is augmented into the state with the buffer (u_{k-1}, ..., u_{k-m-1}).  All
discretisations are exact (matrix exponentials of the augmented [[A, B], [0, 0]]), process
noise by Van Loan's method (C. F. Van Loan, IEEE TAC 23, 1978).

Laws analysed here (and run by :mod:`components.control.controller`)
------------------------------------------------------------
* PID on the tracker estimate at the exposure instant, normalised by the plant:
  delta = (1/G) [kp x + ki e I + (kd / e) v], I_{k+1} = I_k + T x, v = e (x - xs_est).
  kp, ki, kd are dimensionless (time in units of 1/e), so scheduling on e is natural.
* LQR on the delay-augmented state z = (w, buffer), designed by the discrete algebraic
  Riccati equation, around the equilibrium that cancels the estimated offset b
  (delta_eq = -b/G).
* LQG with a state predictor (``lqg``): the filter's estimate at the exposure instant is
  predicted to the actuation instant t_k through the commands still in flight (the command
  buffer), w(t_k) = expm(A d) w(t_k - d) + sum_j Phi_j Gamma_j u_{k-j}, and the undelayed
  LQR gain K_w (DARE of the ZOH model at period T) acts on the prediction.  For a known
  model this removes the delay from the loop (Smith-predictor argument, Astrom & Wittenmark
  sec. 5.8 / 11.4): the delay-free loop Phi - Gamma K_w is stable for any e T, so the limit
  is set by noise, model error, the command limit and the actuator.  As a map on
  (w, buffer) the law is K_w P_pred (:func:`predictor_matrix`).  The command limit is
  explicit: the applied (clipped) command enters the buffer and the predictor, so there
  is no controller state to wind up, and the offset is cancelled through the filter's b.
Both use the steady-state Kalman filter on (w, b) for the analysis; the runtime filter is
the time-varying one with the same model.  The closed loop (plant, filter, law) is one
linear map X_{k+1} = M X_k whose spectral radius decides stability.

P-control sanity check (used in the tests): with no lags and d = T (one frame), the
characteristic polynomial is z^2 - a z + (a - 1) kp with a = exp(e T); Jury's conditions
give stability iff 1 < kp < 1/(a - 1), which exists iff e T < ln 2.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import expm, solve_discrete_are


def delay_split(T: float, latency: float) -> tuple[int, float]:
    """(m, d') with latency d = m T + d', 0 <= d' < T (d' below 1e-12 T taken as 0)."""
    d = max(latency, 0.0)
    m = int(math.floor(d / T + 1e-9))
    dp = d - m * T
    return m, (0.0 if dp < 1e-12 * T else dp)


@dataclass(frozen=True)
class PlantDesign:
    """The numbers the linearised loop depends on (SI).

    Defaults: 60 fps bench camera (thesis 4.3.6) with one frame of latency; the plant gain and
    lags are order-of-magnitude defaults: scenarios identify them from the device models with
    :func:`components.control.tuning.linearise_device`.
    """

    strain_rate: float = 20.0          # e [1/s]
    frame_period: float = 1.0 / 60.0   # T [s]
    latency: float = 1.0 / 60.0        # d [s], exposure to availability
    plant_gain: float = 20e-6          # G = dxs/ddelta [m/V]
    tau_valve: float = 2e-3            # voice coil + membrane [s]
    tau_hydraulic: float = 5e-3        # outlet RC lag [s]
    valve_fn: float = 0.0              # > 0: second-order valve (natural frequency [Hz]) instead of tau_valve
    valve_zeta: float = 0.0            # damping ratio of the second-order valve
    sigma_meas: float = 0.3e-6         # centroid noise per frame [m] (~half a pixel, 0.62 um px)
    q_position: float = 1e-12          # white velocity noise on x [m^2/s] (flow fluctuation)
    q_bias: float = 1e-11              # random walk of the offset b [m^2/s]

    def with_(self, **kw) -> "PlantDesign":
        return replace(self, **kw)

    @property
    def lags(self) -> tuple:
        """Actuator stages: a float is a first-order lag tau, a tuple (wn [rad/s], zeta) a
        second-order valve (used instead of tau_valve when valve_fn > 0)."""
        return actuator_stages(self.tau_valve, self.tau_hydraulic, self.valve_fn, self.valve_zeta)

    @property
    def delay_split(self) -> tuple[int, float]:
        """(m, d') with d = m T + d', 0 <= d' < T."""
        return delay_split(self.frame_period, self.latency)


def gain_schedule(rows, plant_gain: float):
    """(e, gap=None) -> G: ``rows`` [{strain_rate, plant_gain[, gap, gap_exponent]}] interpolated
    linearly in (log e, log |G|), clamped at the ends (the two-way plant's G ~ e^-0.8: a power law
    is what it follows); no rows: the constant ``plant_gain``.

    G also follows the valves' gap h (the outlet resistances ~ 1/h^3 set how much a command
    moves the split): rows with ``gap`` (the gap the row's G was linearised at) and
    ``gap_exponent`` n = d ln G / d ln h there give G(e, h) = G_row(e) (h / h_row(e))^n, with
    h_row and n interpolated in log e like G.  ``gap`` None (or rows without one): G_row(e).
    """
    if not rows:
        return lambda e, gap=None: plant_gain
    try:
        pts = sorted((float(r["strain_rate"]), float(r["plant_gain"]), float(r.get("gap", 0.0)),
                      float(r.get("gap_exponent", 0.0))) for r in rows)
    except (TypeError, KeyError, ValueError, AttributeError) as exc:
        raise ValueError(f"needs [{{strain_rate, plant_gain}}]: {exc}") from None
    if any(e <= 0.0 or g * plant_gain <= 0.0 for e, g, _, _ in pts):
        raise ValueError("strain rates > 0 and gains of plant_gain's sign")
    with_gap = all(h > 0.0 for _, _, h, _ in pts)
    le, lg = np.log([p[0] for p in pts]), np.log([abs(p[1]) for p in pts])
    lh, n = (np.log([p[2] for p in pts]), np.array([p[3] for p in pts])) if with_gap else (None, None)

    def gain(e, gap=None):
        x = math.log(max(e, 1e-9))
        log_g = float(np.interp(x, le, lg))
        if gap is not None and with_gap and gap > 0.0:
            log_g += float(np.interp(x, le, n)) * (math.log(gap) - float(np.interp(x, le, lh)))
        return math.copysign(math.exp(log_g), plant_gain)
    return gain


# ---------------------------------------------------------------------------------------
# continuous models
# ---------------------------------------------------------------------------------------
def actuator_stages(tau_valve: float, tau_hydraulic: float, valve_fn: float = 0.0,
                    valve_zeta: float = 0.0) -> tuple:
    """The actuator chain: (wn, zeta) for a second-order valve, else tau_valve; then tau_hydraulic."""
    st = []
    if valve_fn > 0.0:
        st.append((2.0 * math.pi * valve_fn, float(valve_zeta)))
    elif tau_valve > 0.0:
        st.append(float(tau_valve))
    if tau_hydraulic > 0.0:
        st.append(float(tau_hydraulic))
    return tuple(st)


def actuator_states(lags) -> int:
    """Number of actuator states (a second-order stage has two)."""
    return sum(2 if isinstance(s, tuple) else 1 for s in lags)


def actuator_equilibrium(lags) -> np.ndarray:
    """Actuator states at rest under a unit held command (velocity states 0, outputs 1)."""
    v = []
    for s in lags:
        v.extend([0.0, 1.0] if isinstance(s, tuple) else [1.0])
    return np.array(v)


def saddle_actuator_model(e: float, G: float, lags) -> tuple[np.ndarray, np.ndarray]:
    """A, B of w = (x, a_1, ..., a_n): dx/dt = e x - e G a_n, actuator chain driven by delta.

    A first-order stage tau: tau da/dt = u - a.  A second-order stage (wn, zeta) has the two
    states (s, a), s = (da/dt)/wn:  ds/dt = wn (u - a) - 2 zeta wn s,  da/dt = wn s
    (i.e. a'' + 2 zeta wn a' + wn^2 a = wn^2 u); its output a is the stage's last state.
    """
    lags = tuple(lags)
    n = 1 + actuator_states(lags)
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    A[0, 0] = e
    if lags:
        A[0, n - 1] = -e * G
        i = 1                     # first state of the current stage
        prev = None               # index of the previous stage's output (None: the input)
        for st in lags:
            if isinstance(st, tuple):
                wn, z = st
                A[i, i] = -2.0 * z * wn
                A[i, i + 1] = -wn
                A[i + 1, i] = wn
                if prev is None:
                    B[i, 0] = wn
                else:
                    A[i, prev] = wn
                prev, i = i + 1, i + 2
            else:
                tau = st
                A[i, i] = -1.0 / tau
                if prev is None:
                    B[i, 0] = 1.0 / tau
                else:
                    A[i, prev] = 1.0 / tau
                prev, i = i, i + 1
    else:
        B[0, 0] = -e * G
    return A, B


def estimator_model(e: float, G: float, lags) -> tuple[np.ndarray, np.ndarray]:
    """A, B of (w, b): the saddle + actuator model with the stagnation offset b appended."""
    A0, B0 = saddle_actuator_model(e, G, lags)
    n = A0.shape[0]
    A = np.zeros((n + 1, n + 1))
    A[:n, :n] = A0
    A[0, n] = -e
    B = np.vstack([B0, [[0.0]]])
    return A, B


def plain_saddle_model(e: float) -> np.ndarray:
    """A of (x, xs) with xs a random walk: the tracker's default per-axis model."""
    return np.array([[e, -e], [0.0, 0.0]])


# ---------------------------------------------------------------------------------------
# exact discretisation
# ---------------------------------------------------------------------------------------
def zoh(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Phi = expm(A dt), Gamma = int_0^dt expm(A s) ds B (input held)."""
    n, p = B.shape
    M = np.zeros((n + p, n + p))
    M[:n, :n] = A
    M[:n, n:] = B
    E = expm(M * dt)
    return E[:n, :n], E[:n, n:]


def van_loan(A: np.ndarray, Qc: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Phi and Qd = int_0^dt expm(A s) Qc expm(A' s) ds for white noise of intensity Qc."""
    n = A.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -A
    M[:n, n:] = Qc
    M[n:, n:] = A.T
    E = expm(M * dt)
    Phi = E[n:, n:].T
    Qd = Phi @ E[:n, n:]
    return Phi, 0.5 * (Qd + Qd.T)


def delay_augmented(A: np.ndarray, B: np.ndarray, T: float, m: int, dp: float):
    """F, Gu of z = (w, u_{k-1}, ..., u_{k-m-1}) for the input delay d = m T + d'.

    w is sampled at the exposure instants; see the module docstring.
    """
    n = A.shape[0]
    nb = m + 1
    Phi0, Gam0 = zoh(A, B, T - dp)           # part of the period with u_{k-m}
    if dp > 0.0:
        Phid, Gamd = zoh(A, B, dp)           # first d' of the period with u_{k-m-1}
        Phi = Phi0 @ Phid
        Gam1 = Phi0 @ Gamd
    else:
        Phi, Gam1 = Phi0, np.zeros_like(Gam0)
    F = np.zeros((n + nb, n + nb))
    Gu = np.zeros((n + nb, 1))
    F[:n, :n] = Phi
    if m == 0:
        Gu[:n] = Gam0
    else:
        F[:n, n + m - 1:n + m] = Gam0
    F[:n, n + m:n + m + 1] += Gam1
    # buffer shift: b'_0 = u_k, b'_i = b_{i-1}
    Gu[n, 0] = 1.0
    for i in range(1, nb):
        F[n + i, n + i - 1] = 1.0
    return F, Gu


# ---------------------------------------------------------------------------------------
# designs: Kalman gain, LQR gain
# ---------------------------------------------------------------------------------------
def kalman_steady(design: PlantDesign):
    """Steady (prior) covariance P and gain L of the filter on (w, b) at the frame rate.

    P solves the filter DARE  P = Phi P Phi' - Phi P H'(H P H' + R)^-1 H P Phi' + Qd.
    """
    A, _ = estimator_model(design.strain_rate, design.plant_gain, design.lags)
    n = A.shape[0]
    Qc = np.zeros((n, n))
    Qc[0, 0] = design.q_position
    Qc[n - 1, n - 1] = design.q_bias
    Phi, Qd = van_loan(A, Qc, design.frame_period)
    H = np.zeros((1, n))
    H[0, 0] = 1.0
    R = np.array([[design.sigma_meas ** 2]])
    # the lag states carry no noise: regularise so the DARE is well posed
    Qd = Qd + np.eye(n) * 1e-30
    P = solve_discrete_are(Phi.T, H.T, Qd, R)
    L = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
    return P, L


def lqr_gain(design: PlantDesign, x_weight: float = 1.0 / (1e-6) ** 2,
             u_weight: float = 1.0 / 0.5 ** 2) -> np.ndarray:
    """K of delta = -K z on the delay-augmented nominal model (DARE)."""
    A, B = saddle_actuator_model(design.strain_rate, design.plant_gain, design.lags)
    m, dp = design.delay_split
    F, Gu = delay_augmented(A, B, design.frame_period, m, dp)
    nz = F.shape[0]
    Q = np.zeros((nz, nz))
    Q[0, 0] = x_weight
    Q += np.eye(nz) * 1e-9 * x_weight * 1e-12
    R = np.array([[u_weight]])
    X = solve_discrete_are(F, Gu, Q, R)
    K = np.linalg.solve(R + Gu.T @ X @ Gu, Gu.T @ X @ F)
    return K


def lqr_gain_undelayed(design: PlantDesign, x_weight: float, u_weight: float) -> np.ndarray:
    """K_w of delta_k = -K_w w(t_k): DARE of the ZOH model of w at period T (no delay)."""
    A, B = saddle_actuator_model(design.strain_rate, design.plant_gain, design.lags)
    Phi, Gam = zoh(A, B, design.frame_period)
    n = A.shape[0]
    Q = np.zeros((n, n))
    Q[0, 0] = x_weight
    Q += np.eye(n) * 1e-21 * x_weight
    R = np.array([[u_weight]])
    X = solve_discrete_are(Phi, Gam, Q, R)
    return np.linalg.solve(R + Gam.T @ X @ Gam, Gam.T @ X @ Phi)


def predictor_matrix(A: np.ndarray, B: np.ndarray, T: float, m: int, dp: float) -> np.ndarray:
    """P of w(t_k) = P (w(t_k - d), u_{k-1}, ..., u_{k-m-1}), d = m T + d'.

    u_{k-j} is held on [t_{k-j}, t_{k-j+1}); from t_k - d the first d' carry u_{k-m-1}.
    """
    n = A.shape[0]
    P = np.zeros((n, n + m + 1))
    PhiT, GamT = zoh(A, B, T)
    Phid, Gamd = zoh(A, B, dp) if dp > 0.0 else (np.eye(n), np.zeros((n, 1)))
    Phi_m = np.linalg.matrix_power(PhiT, m)
    P[:, :n] = Phi_m @ Phid
    for j in range(1, m + 1):
        P[:, n + j - 1:n + j] = np.linalg.matrix_power(PhiT, j - 1) @ GamT
    P[:, n + m:n + m + 1] = Phi_m @ Gamd
    return P


def lqg_gain(design: PlantDesign, x_weight: float = 1.0 / (1e-6) ** 2,
             u_weight: float = 1.0 / 0.5 ** 2) -> np.ndarray:
    """The predictor law as a gain on the delay-augmented state: K_w P_pred."""
    A, B = saddle_actuator_model(design.strain_rate, design.plant_gain, design.lags)
    m, dp = design.delay_split
    return lqr_gain_undelayed(design, x_weight, u_weight) @ predictor_matrix(A, B, design.frame_period, m, dp)


# ---------------------------------------------------------------------------------------
# the closed loop as one linear map
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PIDGains:
    """Dimensionless gains: delta = (1/G)[kp x + ki e I + (kd/e) v]."""

    kp: float
    ki: float = 0.0
    kd: float = 0.0


def closed_loop_matrix(design: PlantDesign, law: str, gains=None, gain_factor: float = 1.0,
                       kalman_design: PlantDesign | None = None, lqr_K=None,
                       include_integrator: bool | None = None, plant_lags=None) -> np.ndarray:
    """M of X_{k+1} = M X_k for plant (true gain = gain_factor * G), filter and law.

    See :func:`closed_loop` for the arguments; this is its first return value.
    """
    return closed_loop(design, law, gains, gain_factor, kalman_design, lqr_K, include_integrator,
                       plant_lags)[0]


def closed_loop(design: PlantDesign, law: str, gains=None, gain_factor: float = 1.0,
                kalman_design: PlantDesign | None = None, lqr_K=None,
                include_integrator: bool | None = None, plant_lags=None):
    """(M, N, Ku): X_{k+1} = M X_k + N v_k, u_k = Ku X_k + (Ku_v) v_k folded into N.

    v_k is the centroid noise of frame k (unit variance scaled by the caller): it enters
    through the filter's correction, so N is M's dependence on the measurement y = x + v,
    and the command is u_k = Ku[:nX] X_k + Ku[nX] v_k.

    X = (z_plant (w, buffer), s = prior estimate of (w, b), integrator I).  The filter and
    the law are designed with the nominal ``design`` (and ``kalman_design`` if given);
    ``plant_lags`` (stages as :attr:`PlantDesign.lags`) makes the true plant's actuator differ
    from the design model's (e.g. a second-order valve under a first-order design).
    ``law`` is "pid" (``gains`` a :class:`PIDGains`), "lqr" (``lqr_K`` or designed here) or
    "lqg" (the predictor law; ``lqr_K`` = :func:`lqg_gain`, or designed here).
    """
    e, G, T = design.strain_rate, design.plant_gain, design.frame_period
    m, dp = design.delay_split
    lags = design.lags
    n = 1 + actuator_states(lags)
    nb = m + 1
    p_lags = lags if plant_lags is None else tuple(plant_lags)
    n_p = 1 + actuator_states(p_lags)
    nzp = n_p + nb
    # true plant
    Ap, Bp = saddle_actuator_model(e, gain_factor * G, p_lags)
    Fp, Gup = delay_augmented(Ap, Bp, T, m, dp)
    # filter model (nominal G, with offset b): z_e = (w, b, buffer)
    Ae, Be = estimator_model(e, G, lags)
    ne = n + 1
    Fe, Gue = delay_augmented(Ae, Be, T, m, dp)
    _, L = kalman_steady(kalman_design or design)
    nX = nzp + ne + 1
    iS = slice(nzp, nzp + ne)
    iI = nzp + ne
    nV = nX + 1              # one more column: the measurement noise v of this frame
    # corrected estimate  w_hat = (I - L H) s + L y,   y = x_plant + v
    C_hat = np.zeros((ne, nV))
    H = np.zeros((1, ne))
    H[0, 0] = 1.0
    C_hat[:, iS] = np.eye(ne) - L @ H
    C_hat[:, 0] += L[:, 0]
    C_hat[:, nX] += L[:, 0]
    C_buf = np.zeros((nb, nV))
    C_buf[:, n_p:nzp] = np.eye(nb)
    # the law: u = Ku X
    Ku = np.zeros((1, nV))
    if law == "pid":
        g = gains
        # xs estimate at the exposure instant: G a_n + b (or G u_{k-m-1} without lags)
        xs_row = np.zeros((1, ne))
        xs_row[0, n] = 1.0
        xs_hat = xs_row @ C_hat
        if lags:
            xs_hat = xs_hat + G * C_hat[n - 1:n, :]
        else:
            xs_hat = xs_hat + G * C_buf[m:m + 1, :]
        x_hat = C_hat[0:1, :]
        v_hat = e * (x_hat - xs_hat)
        I_row = np.zeros((1, nV))
        I_row[0, iI] = 1.0
        Ku = (g.kp * x_hat + g.ki * e * I_row + (g.kd / e) * v_hat) / G
    elif law in ("lqr", "lqg"):
        K = lqr_K if lqr_K is not None else (lqr_gain(design) if law == "lqr" else lqg_gain(design))
        Kw, Kb = K[:, :n], K[:, n:]
        # equilibrium cancelling the offset: u_eq = -b/G, z_eq = (0, u_eq.., u_eq..)
        b_hat = C_hat[n:n + 1, :]
        u_eq = -b_hat / G
        ones = np.concatenate([np.zeros(1), actuator_equilibrium(lags)])
        Ku = u_eq * (1.0 + Kw @ ones + Kb.sum()) - Kw @ C_hat[:n, :] - Kb @ C_buf
    else:
        raise ValueError(f"unknown law {law!r}")
    M = np.zeros((nX, nV))
    # plant
    M[:nzp, :nzp] = Fp
    M[:nzp, :] += Gup @ Ku
    # filter prediction: s' = Fe[:ne] (w_hat, buffer) + Gue[:ne] u
    Fe_w, Fe_b = Fe[:ne, :ne], Fe[:ne, ne:]
    M[iS, :] = Fe_w @ C_hat + Fe_b @ C_buf + Gue[:ne] @ Ku
    # integrator
    M[iI, :] = T * C_hat[0, :]
    M[iI, iI] += 1.0
    if include_integrator is None:
        include_integrator = law == "pid" and gains.ki != 0.0
    if not include_integrator:
        M[iI, :] = 0.0          # unused state: park it at 0 (eigenvalue 0)
    return M[:, :nX], M[:, nX], Ku[0]


def noise_response(design: PlantDesign, law: str, gains=None, gain_factor: float = 1.0, **kw) -> dict:
    """Stationary RMS of the cell position and of the command under the centroid noise.

    Discrete Lyapunov equation S = M S M' + sigma^2 N N' + Qd_x (Qd_x: the plant's own
    velocity noise q_position over a frame); returns x_rms [m], u_rms [V] and the spectral
    radius (inf RMS if the loop is unstable).
    """
    from scipy.linalg import solve_discrete_lyapunov

    M, N, Ku = closed_loop(design, law, gains, gain_factor, **kw)
    rad = spectral_radius(M)
    if rad >= 1.0:
        return dict(x_rms=math.inf, u_rms=math.inf, radius=rad)
    s2 = design.sigma_meas ** 2
    W = s2 * np.outer(N, N)
    e, T = design.strain_rate, design.frame_period
    W[0, 0] += design.q_position * (math.expm1(2.0 * e * T) / (2.0 * e) if e > 0 else T)
    S = solve_discrete_lyapunov(M, W)
    Kx, Kv = Ku[:-1], Ku[-1]
    u_var = float(Kx @ S @ Kx + Kv ** 2 * s2)
    return dict(x_rms=float(math.sqrt(max(S[0, 0], 0.0))), u_rms=math.sqrt(max(u_var, 0.0)), radius=rad)


def spectral_radius(M: np.ndarray) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def robust_radius(design: PlantDesign, law: str, gains=None, gain_factors=(1.0,), **kw) -> float:
    """Largest spectral radius over the plant-gain factors (gain uncertainty)."""
    return max(spectral_radius(closed_loop_matrix(design, law, gains, f, **kw)) for f in gain_factors)


def jury_stable(coeffs) -> bool:
    """Jury's stability test of a real polynomial a_0 z^n + ... + a_n (all roots |z| < 1)."""
    a = np.array(coeffs, dtype=float)
    if a[0] < 0:
        a = -a
    n = len(a) - 1
    if n == 0:
        return True
    p1 = np.polyval(a, 1.0)
    pm1 = np.polyval(a, -1.0)
    if p1 <= 0 or (-1) ** n * pm1 <= 0:
        return False
    row = a.copy()
    while len(row) > 1:
        if abs(row[-1]) >= abs(row[0]):
            return False
        k = row[-1] / row[0]
        row = (row - k * row[::-1])[:-1]
    return True

"""Controller tuning and the holdable-strain-rate limit on the linearised plant.

``cosim tune-controller SCENARIO`` reads the scenario's TrackerController parameters
(frame rate, latency, plant gain, valve and hydraulic lags, noise), tunes

* the PID gains (kp, ki, kd, dimensionless: time in units of 1/e) at a grid of strain rates
  (the gain schedule), by a CasADi/IPOPT nonlinear programme over the closed-loop map
  M(g) = M_0 + kp M_kp + ki M_ki + kd M_kd of :func:`components.control.design_plant.closed_loop_matrix`
  (plant + steady Kalman filter + law; M is affine in the gains):

      minimise   sum_j trace(P_j W)
      subject to (M_j(g)/rho)' P_j (M_j(g)/rho) - P_j + C_j(g)' C_j(g) = 0,   j = 1..J

  for the plant gain scaled by the factors f_j (robustness to the uncertain G = dxs/ddelta,
  identified from the models to maybe +-30 %).  P_j is the rho-weighted LQ cost-to-go
  (sum rho^-2k (x_k^2 + r (G u_k)^2) from the initial offsets in W); a finite positive
  P_j exists only if the spectral radius of M_j is below rho, so the programme certifies a
  stability margin (Lyapunov).  It starts from a Nelder-Mead minimiser of the robust
  spectral radius, and the result is checked with numpy eigenvalues;
* the LQR weight ratio (x_ref / u_ref) that maximises robustness over the same factors;
* the LQG (predictor) schedule: per strain rate the command weight and the filter's noise
  intensities, by a grid + multi-start Nelder-Mead search (:func:`tune_lqg`) for the least
  noise-driven position RMS among designs stable for every gain factor, with the gain
  margins (the range of plant-gain factors that stay stable) reported, and its robust limit;

and writes ``scenarios/tuned/<name>.yaml`` that the controller reads (parameter
``tuning``).  With ``--law robust`` it only adds (or replaces) the robust fixed-order law's
schedule at the frame rate (``controller.robust_schedules[fps]``,
:mod:`components.control.robust_law`, e T 0.1..0.87 on the commissioned gain schedule) and
its robust limit (``limits.robust_max_strain_rate[fps]``), keeping the rest of the file.  It also reports the highest holdable strain rate against the camera frame
rate (15, 60, 500, 1000 fps, latency one frame): the largest e for which some gains
stabilise the loop for all gain factors, found by bisection, with and without the actuator
lags (which tells whether the camera or the valve/hydraulics limits).  Reference limit:
P control with one frame of delay and no lags holds iff e T < ln 2 (Jury; see
:mod:`components.control.design_plant`).

:func:`linearise_device` identifies G and the lag from the chip network and valve models
by finite differences of their steady states (once those components exist).
"""
from __future__ import annotations

import argparse
import bisect
import itertools
import math
import sys
from pathlib import Path

import numpy as np
import yaml
from scipy.optimize import minimize

from components.control.design_plant import (PIDGains, PlantDesign, actuator_states, closed_loop_matrix, lqg_gain,
                                             lqr_gain, noise_response, spectral_radius)

GAIN_FACTORS = (0.7, 1.0, 1.3)          # the plant gain is known to +-30 % (issue 16)
FRAME_RATES = (15.0, 60.0, 500.0, 1000.0)


def highest_holdable(ok, lo: float, hi: float, rtol: float) -> float:
    """Largest e in [lo, hi) with ok(e), for ok true below a threshold and false above it:
    bisection in ln e to a relative width rtol (0 when ok(lo) is false)."""
    if not ok(lo):
        return 0.0
    while hi / lo > 1 + rtol:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


# ---------------------------------------------------------------------------------------
# PID: affine closed loop, robust radius, Nelder-Mead, CasADi
# ---------------------------------------------------------------------------------------

def _um(design: PlantDesign) -> PlantDesign:
    """The same plant with lengths in micrometres (eigenvalues unchanged, O(1) entries)."""
    return design.with_(plant_gain=design.plant_gain * 1e6, sigma_meas=design.sigma_meas * 1e6,
                        q_position=design.q_position * 1e12, q_bias=design.q_bias * 1e12)


def pid_affine(design: PlantDesign, gain_factor: float = 1.0):
    """(M0, M_kp, M_ki, M_kd): M(g) = M0 + kp M_kp + ki M_ki + kd M_kd."""
    d = _um(design)
    f = lambda g: closed_loop_matrix(d, "pid", PIDGains(*g), gain_factor, include_integrator=True)
    M0 = f((0.0, 0.0, 0.0))
    return M0, f((1.0, 0.0, 0.0)) - M0, f((0.0, 1.0, 0.0)) - M0, f((0.0, 0.0, 1.0)) - M0


class RobustPID:
    """Robust spectral radius of the PID loop over the plant-gain factors (cached maps)."""

    def __init__(self, design: PlantDesign, gain_factors=GAIN_FACTORS):
        self.design = design
        self.factors = tuple(gain_factors)
        self.maps = [pid_affine(design, f) for f in self.factors]

    def matrix(self, g, j):
        M0, Mp, Mi, Md = self.maps[j]
        return M0 + g[0] * Mp + g[1] * Mi + g[2] * Md

    def radius(self, g) -> float:
        if g[0] <= 0 or g[1] <= 0 or g[2] < 0:
            return 10.0
        return max(spectral_radius(self.matrix(g, j)) for j in range(len(self.factors)))

    def best(self, starts=((1.5, 0.1, 0.5), (1.2, 0.05, 0.2), (2.5, 0.2, 1.0), (1.1, 0.02, 0.05))):
        best = None
        for s in starts:
            r = minimize(self.radius, np.array(s), method="Nelder-Mead",
                         options=dict(xatol=1e-4, fatol=1e-6, maxiter=600))
            if best is None or r.fun < best.fun:
                best = r
        return PIDGains(*best.x), float(best.fun)


def tune_pid_casadi(design: PlantDesign, gain_factors=GAIN_FACTORS, rho: float | None = None,
                    r_u: float = 0.1, init: PIDGains | None = None, horizon: float = 40.0):
    """Tune (kp, ki, kd) with CasADi/IPOPT; returns (gains, info).

    The cost is the rho-weighted LQ cost J = sum_j sum_k rho^-2k (x_k^2 + r_u (G u_k)^2)
    of the closed loops X_{k+1} = M_j(g) X_k (plant gain factors f_j) from unit offsets of
    every state (the first: cell 1 um off and seen there), unrolled over
    ``horizon`` / e (in frames) with exact derivatives (CasADi AD).  rho^-2k grows faster
    than any loop with spectral radius below rho decays, so J is finite only for loops
    with a stability margin and the minimiser keeps it (the cost is a barrier); the answer
    is checked with numpy eigenvalues (robust spectral radius < 1), otherwise the
    Nelder-Mead starting point (the minimiser of the robust spectral radius) is kept.
    """
    import casadi as ca

    rob = RobustPID(design, gain_factors)
    g0, r0 = (init, rob.radius((init.kp, init.ki, init.kd))) if init else rob.best()
    if r0 >= 1.0:
        return g0, dict(status="unstabilisable", radius=r0)
    if rho is None:
        rho = min(0.999, max(r0 + 0.5 * (1.0 - r0), 0.98))
    nX = rob.maps[0][0].shape[0]
    d = _um(design)
    G = d.plant_gain
    n = 1 + actuator_states(d.lags)
    m, _ = d.delay_split
    nzp = n + m + 1
    N = int(min(max(horizon / (design.strain_rate * design.frame_period), 50), 400))
    X0 = np.eye(nX)              # every state offset by one unit: excites every mode
    X0[nzp, 0] = 1.0             # the first column: the cell 1 um off and seen there
    g = ca.MX.sym("g", 3)
    X = ca.MX.sym("X", nX, nX)
    J = 0
    for j in range(len(rob.factors)):
        M0, Mp, Mi, Md = (ca.DM(a) for a in rob.maps[j])
        M = (M0 + g[0] * Mp + g[1] * Mi + g[2] * Md) / rho      # scaled: X~_k = rho^-k X_k
        step = ca.Function("step", [X, g], [M @ X])
        traj = step.mapaccum("traj", N)(ca.DM(X0), ca.repmat(g, 1, N))   # nX x (2N)
        u = G * (M0[n, :] + g[0] * Mp[n, :] + g[1] * Mi[n, :] + g[2] * Md[n, :]) @ traj
        J = J + ca.sumsqr(traj[0, :]) + r_u * ca.sumsqr(u)
    nlp = dict(x=g, f=J)
    solver = ca.nlpsol("tune", "ipopt", nlp, dict(
        ipopt=dict(print_level=0, max_iter=200, tol=1e-8, hessian_approximation="limited-memory"),
        print_time=False))
    J0 = float(ca.Function("J", [g], [J])(ca.DM([g0.kp, g0.ki, g0.kd])))
    sol = solver(x0=[g0.kp, g0.ki, g0.kd], lbx=[1e-3, 1e-4, 0.0], ubx=[50.0, 50.0, 20.0])
    stats = solver.stats()
    gopt = np.array(sol["x"]).ravel()
    r_opt = rob.radius(gopt)
    if not (r_opt < max(rho, r0) + 1e-9 and float(sol["f"]) <= J0):
        return g0, dict(status="nelder-mead", radius=r0, rho=rho, ipopt=stats["return_status"])
    return PIDGains(*(float(v) for v in gopt)), dict(
        status="casadi", radius=r_opt, rho=rho, cost=float(sol["f"]), cost_start=J0,
        radius_start=r0, ipopt=stats["return_status"])


# ---------------------------------------------------------------------------------------
# LQR robustness and the holdable limit
# ---------------------------------------------------------------------------------------
LQR_U_REFS = (0.05, 0.2, 0.5, 2.0, 10.0)


def lqr_robust(design: PlantDesign, gain_factors=GAIN_FACTORS, u_refs=LQR_U_REFS, x_ref=1e-6):
    """(best u_ref, robust radius) of the LQG loop over a grid of weight ratios."""
    d = _um(design)
    best = (None, math.inf)
    for u_ref in u_refs:
        K = lqr_gain(d, x_weight=1.0 / (x_ref * 1e6) ** 2, u_weight=1.0 / u_ref ** 2)
        r = max(spectral_radius(closed_loop_matrix(d, "lqr", None, f, lqr_K=K)) for f in gain_factors)
        if r < best[1]:
            best = (u_ref, r)
    return best


LQG_U_RATIOS = tuple(float(v) for v in np.geomspace(0.1, 1000.0, 17))


def choose_lqg_weight(design: PlantDesign, delta_max: float, x_ref: float = 1e-6,
                      gain_factors=GAIN_FACTORS, u_ratios=LQG_U_RATIOS) -> dict:
    """The command weight u_ref of the predictor law, chosen against noise, gain error and limit.

    For each u_ref = ratio x_ref / |G| (the command that moves the stagnation point by
    x_ref, times the ratios of the grid): the LQG loop (x weight 1/x_ref^2, u weight 1/u_ref^2) for
    every plant-gain factor, its spectral radius and the stationary RMS of the position and
    the command under the centroid noise sigma_meas (:func:`noise_response`).  Feasible: all
    radii < 1 and 3 u_rms < delta_max (the noise alone must not drive the command into its
    limit).  Chosen: the feasible u_ref with the smallest worst-case position RMS; with no
    feasible one, the most robust (smallest worst radius), flagged ``feasible: False``.
    """
    d = _um(design)
    rows = []
    for u_ref in (r * x_ref / abs(design.plant_gain) for r in u_ratios):
        K = lqg_gain(d, x_weight=1.0 / (x_ref * 1e6) ** 2, u_weight=1.0 / u_ref ** 2)
        res = [noise_response(d, "lqg", None, f, lqr_K=K) for f in gain_factors]
        rows.append(dict(u_ref=u_ref, x_rms=max(r["x_rms"] for r in res) * 1e-6,
                         u_rms=max(r["u_rms"] for r in res), radius=max(r["radius"] for r in res)))
    ok = [r for r in rows if r["radius"] < 1.0 and 3.0 * r["u_rms"] < delta_max]
    best = dict(min(ok, key=lambda r: r["x_rms"]), feasible=True) if ok else \
        dict(min(rows, key=lambda r: r["radius"]), feasible=False)
    return best


def _theta_box(d_um: PlantDesign):
    """Bounds of theta: u_ratio in [1e-2, 1e4] (beyond, cheap or frozen control: the search
    would drift), the filter's noise intensities from the design's own (physical) values up to
    1e8 um^2/s.  A filter quieter than the physical noise looks robust in the linear
    analysis, but in the device its innovations under a gain error leave the tracker's gate
    and the track is lost at capture (measured: e 17.9 1/s, gain x0.7, MISSED_FRAMES)."""
    lo = np.array([-2.0, math.log10(d_um.q_bias), math.log10(d_um.q_position)])
    return lo, np.array([4.0, 8.0, 8.0])



def _lqg_loop(d_um: PlantDesign, theta, gain_factor: float):
    """noise_response of the LQG loop for log10 (u_ratio, q_bias, q_position) = theta (um units).

    theta is clipped to the box of :func:`_theta_box`.
    """
    theta = np.clip(theta, *_theta_box(d_um))
    u_ref = 10.0 ** theta[0] / abs(d_um.plant_gain)
    dk = d_um.with_(q_bias=10.0 ** theta[1], q_position=10.0 ** theta[2])
    K = lqg_gain(d_um, x_weight=1.0, u_weight=1.0 / u_ref ** 2)
    return noise_response(d_um, "lqg", None, gain_factor, lqr_K=K, kalman_design=dk)


def tune_lqg(design: PlantDesign, delta_max: float, gain_factors=GAIN_FACTORS, starts: int = 4,
             rho: float = 0.98, init=None) -> dict:
    """Robust LQG: command weight and filter noise intensities, multi-start search.

    Parameters theta = log10 of (u_ref |G| / x_ref, q_bias [um^2/s], q_position [um^2/s]),
    x_ref = 1 um:
    the LQR weight ratio and the Kalman filter's bandwidth (its model noise is a design
    knob: the filter's b absorbs a gain error as an offset).  Objective: where every
    plant-gain factor gives a spectral radius below ``rho`` and the noise-driven command
    3 u_rms stays inside delta_max, the worst stationary position RMS under the centroid
    noise (log); elsewhere a penalty above every feasible value that decreases with the
    worst radius and the command excess (so an infeasible e still gets its most robust
    design, flagged by ``radius`` >= rho).  Search: a 7 x 3 x 3 grid, then Nelder-Mead from the
    ``starts`` best grid points (multi-start: the radius is not convex in theta).  Returns
    the chosen design with its worst radius, noise RMS and the gain margins: the range of
    plant-gain factors [lo, hi] over which the loop stays stable (bisection).  ``init`` (a
    previous ``theta``) is the only start unless its optimum is
    infeasible (then the grid starts): a schedule built by continuation in e stays on one
    branch of designs and varies smoothly, so interpolating it in e is meaningful.
    """
    d = _um(design)

    def cost(th):
        res = [_lqg_loop(d, th, f) for f in gain_factors]
        rad = max(r["radius"] for r in res)
        u = max(r["u_rms"] for r in res)
        if rad < rho and 3.0 * u <= delta_max:
            return math.log(max(r["x_rms"] for r in res))       # feasible: least noise
        return 100.0 + rad + (max(0.0, 3.0 * u / delta_max - 1.0) if math.isfinite(u) else 1.0)

    grid = [np.array(t, float) for t in itertools.product(np.linspace(-1, 3, 7), (1.0, 3.0, 5.0),
                                                         (0.0, 2.0, 4.0))]
    nm = dict(method="Nelder-Mead", options=dict(xatol=0.02, fatol=1e-4, maxiter=150))
    best = minimize(cost, np.asarray(init, float), **nm) if init is not None else None
    if best is None or best.fun >= 100.0:           # no previous design, or it became infeasible
        scored = sorted(((cost(t), i) for i, t in enumerate(grid)))
        for _, i in scored[:starts]:
            r = minimize(cost, grid[i], **nm)
            if best is None or r.fun < best.fun:
                best = r
    th = np.clip(best.x, *_theta_box(d))
    res = [_lqg_loop(d, th, f) for f in gain_factors]
    out = dict(u_ref=float(10.0 ** th[0] * 1e-6 / abs(design.plant_gain)),     # x_ref = 1 um
               q_bias=float(10.0 ** th[1] * 1e-12), q_position=float(10.0 ** th[2] * 1e-12),
               radius=max(r["radius"] for r in res), x_rms=max(r["x_rms"] for r in res) * 1e-6,
               u_rms=max(r["u_rms"] for r in res))
    out["gain_margin"] = _gain_margin(lambda f: _lqg_loop(d, th, f)["radius"] < 1.0)
    out["theta"] = [round(float(v), 4) for v in th]
    return out


def _gain_margin(stable, lo=0.05, hi=20.0, rtol=0.01) -> list:
    """[f_lo, f_hi]: the plant-gain factors around 1 for which ``stable(f)`` holds."""
    if not stable(1.0):
        return [math.nan, math.nan]
    edges = []
    for far in (lo, hi):
        a, b = 1.0, far
        if stable(far):
            edges.append(far)
            continue
        while abs(b / a - 1.0) > rtol:
            m = math.sqrt(a * b)
            a, b = (m, b) if stable(m) else (a, m)
        edges.append(a)
    return [round(edges[0], 3), round(edges[1], 3)]


def max_strain_rate(design: PlantDesign, law: str = "pid", gain_factors=GAIN_FACTORS,
                    e_lo: float = 0.1, e_hi: float | None = None, rtol: float = 0.02) -> float:
    """Largest e at which some gains of ``law`` stabilise the loop for all gain factors."""
    def ok(e):
        d = design.with_(strain_rate=e)
        try:
            if law == "pid":
                return RobustPID(d, gain_factors).best()[1] < 1.0
            return lqr_robust(d, gain_factors)[1] < 1.0
        except np.linalg.LinAlgError:         # no finite steady Kalman filter (e T ~ 4): not holdable
            return False
    if e_hi is None:
        e_hi = 4.0 / max(design.frame_period, 1e-6)
    if ok(e_hi):
        return e_hi
    return highest_holdable(ok, e_lo, e_hi, rtol)


def fixed_gain_limit(design: PlantDesign, gains: PIDGains, e_lo: float, e_hi: float,
                     gain_factor: float = 1.0, scheduled: bool = True, rtol: float = 1e-3,
                     plant_lags=None) -> float:
    """The e at which a given (dimensionless) PID loses stability, by bisection.

    ``scheduled``: the dimensionless gains are kept (the controller's schedule clamped at
    its last row); otherwise the physical gains of ``design.strain_rate`` are frozen.
    ``plant_lags``: the true plant's actuator stages when they differ from the design model
    (e.g. ``design.with_(valve_fn=64.3, valve_zeta=0.25).lags`` under a first-order design).
    """
    e0 = design.strain_rate

    def radius(e):
        g = gains if scheduled else PIDGains(gains.kp, gains.ki * e0 / e, gains.kd * e / e0)
        return spectral_radius(closed_loop_matrix(design.with_(strain_rate=e), "pid", g, gain_factor,
                                                  plant_lags=plant_lags))
    lo, hi = e_lo, e_hi
    if radius(lo) >= 1.0 or radius(hi) < 1.0:
        raise ValueError("the bracket does not contain the stability limit")
    while hi - lo > rtol * lo:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if radius(mid) < 1.0 else (lo, mid)
    return 0.5 * (lo + hi)


def limits_vs_frame_rate(design: PlantDesign, frame_rates=FRAME_RATES, gain_factors=GAIN_FACTORS):
    """Highest holdable e per frame rate (latency one frame): PID, LQR, and camera-only PID."""
    rows = []
    for fps in frame_rates:
        T = 1.0 / fps
        d = design.with_(frame_period=T, latency=T)
        rows.append(dict(
            frame_rate=fps,
            pid=max_strain_rate(d, "pid", gain_factors),
            lqr=max_strain_rate(d, "lqr", gain_factors),
            pid_camera_only=max_strain_rate(d.with_(tau_valve=0.0, tau_hydraulic=0.0, valve_fn=0.0), "pid", gain_factors),
            p_control_bound=math.log(2.0) * fps))
    return rows


# ---------------------------------------------------------------------------------------
# identification from the device models
# ---------------------------------------------------------------------------------------
def linearise_device(chip_parameters: dict | None = None, q_main: float = 2e-9 / 60,
                     q_cell: float = 0.0, gap_bias: float = 100e-6, dgap_per_volt: float = -20e-6,
                     dgap: float = 1e-6) -> dict:
    """G = d x_stagnation / d delta from the chip network's steady state (finite differences).

    delta opens one valve and closes the other: gap_left = gap_bias + dgap_per_volt delta/2,
    gap_right = gap_bias - dgap_per_volt delta/2 (command_left = bias + delta/2).
    ``dgap_per_volt`` is the valve's static d gap / d command at the bias (from the valve
    model: force Kf V/R against the membrane stiffness).  Returns G, the strain rate at the
    operating point and the chip's slowest time constant (the hydraulic lag).
    """
    from components.fluidics.chip import ChipNetwork

    def steady(gl, gr):
        chip = ChipNetwork(name="chip", **(chip_parameters or {}))
        chip.set_inputs(dict(q_main=q_main, q_cell=q_cell, gap_left=gl, gap_right=gr))
        chip.do_step(0.0, 100.0)          # exact exponential: settles all RC modes
        return chip.get_outputs(), chip
    out_p, chip = steady(gap_bias + dgap / 2, gap_bias - dgap / 2)
    out_m, _ = steady(gap_bias - dgap / 2, gap_bias + dgap / 2)
    # the two states differ in gl - gr by 2 dgap (+dgap vs -dgap)
    dxs_dgapdiff = (out_p["x_stagnation"] - out_m["x_stagnation"]) / (2.0 * dgap)   # per (gl - gr)
    G = dxs_dgapdiff * dgap_per_volt       # gl - gr = dgap_per_volt * delta
    tau = float("nan")
    try:
        A = chip.linear_system()[0] if hasattr(chip, "linear_system") else None
        if A is not None:
            ev = np.linalg.eigvals(A)
            ev = ev[np.abs(ev) > 1e-12]
            tau = float(1.0 / np.min(np.abs(ev.real)))
    except Exception:  # noqa: BLE001
        pass
    return dict(plant_gain=float(G), strain_rate=float(out_p["strain_rate"]),
                tau_hydraulic=tau, dxs_dgap=float(dxs_dgapdiff))


# ---------------------------------------------------------------------------------------
# the CLI
# ---------------------------------------------------------------------------------------
_DESIGN_KEYS = dict(frame_rate=None, latency="latency", plant_gain="plant_gain",
                    tau_valve="tau_valve", tau_hydraulic="tau_hydraulic",
                    valve_fn="valve_fn", valve_zeta="valve_zeta",
                    sigma_meas="sigma_meas", q_position="q_position", q_bias="q_bias")
_UNITS = dict(frame_rate="Hz", latency="s", plant_gain="m/V", tau_valve="s", tau_hydraulic="s",
              valve_fn="Hz", valve_zeta="1",
              sigma_meas="m", q_position="m^2/s", q_bias="m^2/s")


def measurement_latency(frame_period: float, exposure: float, camera_latency: float = 0.0) -> float:
    """Age of the position a frame shows when the law acts on it [s]: the camera delivers frame
    k (exposed over [t_k, t_k + t_exp]) at t_k + L, L = max(camera latency or one frame period,
    t_exp) (:mod:`components.camera.camera`), and the position it reports is the one at the
    exposure midpoint, so the delay from measurement to actuation is L - t_exp / 2 (15.67 ms at
    60 fps with the bench camera's 2 ms exposure, not T)."""
    if not 0.0 <= exposure <= frame_period * (1.0 + 1e-12):
        raise ValueError(f"exposure {exposure:g} s outside [0, frame period {frame_period:g} s]")
    return max(camera_latency or frame_period, exposure) - 0.5 * exposure


def camera_timing(sc: dict) -> dict | None:
    """(frame_rate [Hz], exposure [s], latency [s], 0 = one frame) of the scenario's camera, the
    camera catalogue's values where its parameters leave them at 0; None without a camera."""
    from cosim.units import parse_quantity

    from components.camera.camera import load_catalogue

    for comp in (sc.get("components") or {}).values():
        if str(comp.get("type", "")).endswith("camera:Camera"):
            p = comp.get("parameters") or {}
            cam = load_catalogue()["cameras"][p.get("camera", "bench_60fps")]
            val = lambda key, unit: (float(p[key]) if isinstance(p.get(key), (int, float))
                                     else parse_quantity(str(p[key]), unit)) if key in p else 0.0
            return dict(frame_rate=val("frame_rate", "1/s") or float(cam["frame_rate"]),
                        exposure=val("exposure", "s") or float(cam["exposure"]),
                        latency=val("latency", "s") or float(cam["latency"] or 0.0))
    return None


def design_from_scenario(path: Path, frame_rate: float | None = None,
                         exposure: float | None = None) -> tuple[PlantDesign, str, dict]:
    """The design plant of the scenario's TrackerController; its latency is the camera's
    :func:`measurement_latency` (frame period, exposure and latency of the scenario's camera,
    so the design and the device cannot disagree), the controller's ``latency`` parameter only
    without a camera.  ``frame_rate`` / ``exposure`` override the scenario's (the camera's
    latency is then one frame period at that rate); a frame rate other than the camera's needs
    the exposure (another camera runs there: ValueError)."""
    from cosim.units import parse_quantity

    from cosim.scenario import read_scenario

    _, sc = read_scenario(path)          # assembly expanded, references resolved, commissioned
    params = {}
    for comp in (sc.get("components") or {}).values():
        if str(comp.get("type", "")).endswith("controller:TrackerController"):
            params = comp.get("parameters") or {}
            break
    kw = {}
    for key, unit in _UNITS.items():
        if key in params:
            v = params[key]
            kw[key] = float(v) if isinstance(v, (int, float)) else parse_quantity(str(v), unit)
    fps = frame_rate or kw.pop("frame_rate", 60.0)
    kw.pop("frame_rate", None)
    cam = camera_timing(sc)
    if cam is not None:
        same_rate = frame_rate is None or abs(frame_rate - cam["frame_rate"]) < 1e-9 * frame_rate
        if not same_rate and exposure is None:
            raise ValueError(f"the scenario's camera runs at {cam['frame_rate']:g} fps, not {frame_rate:g}: give the "
                             f"exposure of the camera at that rate (--exposure; cosim envelope's Kodak: 5e-5 s)")
        kw["latency"] = measurement_latency(1.0 / fps, cam["exposure"] if exposure is None else exposure,
                                            cam["latency"] if same_rate else 0.0)
    elif exposure is not None or frame_rate is not None or "latency" not in kw:
        kw["latency"] = measurement_latency(1.0 / fps, exposure or 0.0)
    return PlantDesign(frame_period=1.0 / fps, **kw), sc.get("name", Path(path).stem), params


def max_strain_rate_lqg(design: PlantDesign, delta_max: float, gain_factors=GAIN_FACTORS,
                        rtol: float = 0.05, gain_at=None) -> float:
    """Largest e at which :func:`tune_lqg` finds a design stable for every gain factor
    (``gain_at``: e -> the plant's G there, default the design's)."""
    at = _at(design, gain_at)
    ok = lambda e: tune_lqg(at(e), delta_max, gain_factors, starts=2)["radius"] < 1.0
    return highest_holdable(ok, 0.05 / design.frame_period, 2.0 / design.frame_period, rtol)


def _at(design: PlantDesign, gain_at):
    """e -> the design at e, with the plant gain of ``gain_at`` (None: the design's)."""
    G = gain_at or (lambda e: design.plant_gain)
    return lambda e: design.with_(strain_rate=float(e), plant_gain=G(float(e)))


BRANCH_JUMP = 1.0      # decades: adjacent schedule rows further apart in any parameter are other branches
_KEYS = ("u_ref", "q_bias", "q_position")


def _same_branch(lo: dict, hi: dict) -> bool:
    return all(abs(math.log10(float(hi[k]) / float(lo[k]))) <= BRANCH_JUMP for k in _KEYS)


def schedule_row_at(rows, e: float) -> tuple[float, float, float]:
    """(u_ref, q_bias, q_position) of an ``lqg_schedule`` at e (what the controller applies).

    Between two rows of one design branch each is linear in log e; between rows of
    different branches (a parameter differs by more than ``BRANCH_JUMP`` decades: the
    continuation in e restarted) the nearer row in log e, the lower one below the
    log-midpoint.  Interpolating across branches gives designs neither row is: the two-way
    plant's rows at 21.03 and 23.75 1/s (u_ref 0.00024 vs 0.043 V) interpolate at 22.35 1/s
    to a loop unstable for the gain factor 0.6 (radius 1.026), where either row alone is
    stable (0.987, 0.981).  Clamped at the ends.
    """
    return schedule_interpolator(rows)(e)


def schedule_interpolator(rows):
    """e -> :func:`schedule_row_at` (rows, e), with the rows sorted and their logarithms taken
    once (the controller evaluates it for every new strain rate of its models)."""
    rows = sorted(rows, key=lambda r: float(r["strain_rate"]))
    le = [math.log(float(r["strain_rate"])) for r in rows]
    logs = [[math.log(float(r[k])) for r in rows] for k in _KEYS]
    same = [_same_branch(lo, hi) for lo, hi in zip(rows, rows[1:])]
    last = max(len(rows) - 2, 0)

    def at(e: float) -> tuple[float, float, float]:
        x = math.log(max(e, 1e-9))
        i = min(max(bisect.bisect_right(le, x) - 1, 0), last)
        if len(rows) > 1 and le[i] < x < le[i + 1] and not same[i]:
            row = rows[i] if x < 0.5 * (le[i] + le[i + 1]) else rows[i + 1]
            return tuple(float(row[k]) for k in _KEYS)
        return tuple(math.exp(float(np.interp(x, le, lk))) for lk in logs)
    return at


def check_points(lo: dict, hi: dict) -> list[float]:
    """Where the controller's design between two schedule rows is checked: the log-midpoint,
    and for rows of different branches each row there (just below and above it)."""
    e_mid = math.sqrt(float(lo["strain_rate"]) * float(hi["strain_rate"]))
    return [e_mid] if _same_branch(lo, hi) else [e_mid * (1 - 1e-9), e_mid * (1 + 1e-9)]


def interpolated_radius(design: PlantDesign, rows, gain_factor: float) -> float:
    """Spectral radius of the LQG loop the controller runs at ``design.strain_rate`` (its
    schedule interpolated there, :func:`schedule_row_at`) for the true gain factor."""
    u_ref, q_bias, q_position = schedule_row_at(rows, design.strain_rate)
    d = _um(design)
    K = lqg_gain(d, x_weight=1.0, u_weight=1.0 / u_ref ** 2)
    dk = d.with_(q_bias=q_bias * 1e12, q_position=q_position * 1e12)
    return noise_response(d, "lqg", None, gain_factor, lqr_K=K, kalman_design=dk)["radius"]


def _schedule_row(e: float, r: dict) -> dict:
    return dict(strain_rate=round(float(e), 4), **{k: (float(f"{v:.5g}") if isinstance(v, float) else v)
                                                   for k, v in r.items()})


def lqg_schedule(design: PlantDesign, delta_max: float, e_top: float, gain_factors=GAIN_FACTORS,
                 n: int = 8, log=print, gain_at=None, rho: float = 0.98, refine: int = 4) -> list:
    """:func:`tune_lqg` on a log grid of e up to e_top (continuation: each e starts from the
    previous design; the plant gain of ``gain_at`` there): the controller's ``lqg_schedule``,
    then :func:`refine_schedule`."""
    at = _at(design, gain_at)
    rows, theta = [], None
    for e in np.geomspace(max(0.5, e_top / 30), e_top, n):
        rows.append(_tuned_row(at, e, delta_max, gain_factors, theta, log))
        theta = rows[-1]["theta"]
    return refine_schedule(design, rows, delta_max, gain_factors, log, gain_at, rho, refine)


def _tuned_row(at, e, delta_max, gain_factors, init, log) -> dict:
    r = tune_lqg(at(e), delta_max, gain_factors, init=init)
    log(f"  lqg e = {e:8.2f} 1/s: u_ref {r['u_ref']:.3g} V, q_bias {r['q_bias']:.3g}, q_position "
        f"{r['q_position']:.3g} m^2/s, radius {r['radius']:.4f}, x_rms {r['x_rms'] * 1e6:.3f} um, "
        f"gain margin {r['gain_margin']}")
    return _schedule_row(e, r)


def refine_schedule(design: PlantDesign, rows: list, delta_max: float, gain_factors=GAIN_FACTORS, log=print,
                    gain_at=None, rho: float = 0.98, depth: int = 4) -> list:
    """Rows inserted where the schedule, as the controller interpolates it, is not robust.

    The controller applies the rows as :func:`schedule_row_at` does (log-interpolated within
    a branch, the nearer row across one), and a design between two rows need not be robust
    for every gain factor though each row is at its own e.  So each interval is checked at
    :func:`check_points` for every gain factor and, where the worst radius there is not
    below ``rho`` (the rows' own criterion), a tuned row is inserted at its log-midpoint
    (started from the interval's lower row); the new intervals are checked again, ``depth``
    times; an interval still failing then is logged.
    """
    at = _at(design, gain_at)
    rows = sorted(rows, key=lambda r: r["strain_rate"])
    for level in range(depth + 1):
        added = []
        for lo, hi in zip(rows[:-1], rows[1:]):
            e_mid = math.sqrt(lo["strain_rate"] * hi["strain_rate"])
            worst = max(interpolated_radius(at(e), rows, f) for e in check_points(lo, hi) for f in gain_factors)
            if worst < rho:
                continue
            if level == depth:
                log(f"  lqg e = {e_mid:8.2f} 1/s: interpolated design's worst radius {worst:.4f}, left")
                continue
            log(f"  lqg e = {e_mid:8.2f} 1/s: interpolated design's worst radius {worst:.4f}: row added")
            new = _tuned_row(at, e_mid, delta_max, gain_factors, lo["theta"], log)
            if new["radius"] < worst:
                added.append(new)
        if not added:
            break
        rows = sorted(rows + added, key=lambda r: r["strain_rate"])
    return rows


def tune(design: PlantDesign, gain_factors=GAIN_FACTORS, e_grid=None, log=print, delta_max: float = 0.15,
         gain_at=None) -> dict:
    """The schedule, the LQR weight and the limits for one design (see module docstring);
    ``gain_at``: e -> G, the commissioned gain schedule (the LQG designs use it)."""
    e_pid = max_strain_rate(design, "pid", gain_factors)
    if e_grid is None:
        e_top = 0.9 * e_pid
        e_grid = [float(v) for v in np.geomspace(max(0.5, e_top / 30), e_top, 6)]
    schedule = []
    for e in e_grid:
        g, info = tune_pid_casadi(design.with_(strain_rate=e), gain_factors)
        log(f"  e = {e:8.2f} 1/s: kp {g.kp:.3f} ki {g.ki:.4f} kd {g.kd:.3f}  "
            f"radius {info.get('radius', float('nan')):.4f} ({info['status']})")
        schedule.append(dict(strain_rate=round(e, 4), kp=round(float(g.kp), 5),
                             ki=round(float(g.ki), 6), kd=round(float(g.kd), 5),
                             spectral_radius=round(float(info.get("radius", float("nan"))), 5),
                             method=info["status"]))
    u_ref, r_lqr = lqr_robust(design.with_(strain_rate=e_grid[len(e_grid) // 2]), gain_factors)
    e_lqg = max_strain_rate_lqg(design, delta_max, gain_factors, gain_at=gain_at)
    log(f"  lqg robust limit {e_lqg:.1f} 1/s")
    return dict(pid_schedule=schedule, lqr_x_ref=1e-6, lqr_u_ref=float(u_ref),
                lqg_schedule=lqg_schedule(design, delta_max, e_lqg, gain_factors, log=log, gain_at=gain_at),
                pid_max_strain_rate=e_pid, lqr_max_strain_rate=max_strain_rate(design, "lqr", gain_factors),
                lqg_max_strain_rate=e_lqg)


def robust_schedule(design: PlantDesign, delta_max: float, gain_factors=GAIN_FACTORS, gain_at=None,
                    eT_range=(0.1, 0.87), n: int = 10, log=print, order: int = 3,
                    sigma_command: float | None = None) -> dict:
    """The robust law's schedule at the design's frame rate (:func:`components.control.robust_law.schedule`,
    e T in ``eT_range``, holding [min, max] of the gain factors, the command-limit constraint at
    the centroid noise ``sigma_command``) and its robust limit
    (:func:`components.control.robust_law.robust_top`)."""
    from components.control.robust_law import robust_top, schedule

    T = design.frame_period
    k = (min(gain_factors), max(gain_factors))
    rows = schedule(design, delta_max, eT_range[0] / T, eT_range[1] / T, n=n, gain_at=gain_at, k_range=k, log=log,
                    order=order, sigma_command=sigma_command)
    return dict(rows=rows, max_strain_rate=robust_top(design, rows, k, gain_at))


def _run_robust(args, design, name, params, delta_max, factors) -> int:
    """tune-controller --law robust: add the robust schedule at this frame rate to the tuned YAML."""
    from components.control.design_plant import gain_schedule

    fps = 1.0 / design.frame_period
    print(f"tune-controller {name} --law robust: {fps:g} fps, d = {design.latency * 1e3:.3f} ms (the frame's age at "
          f"actuation), order {args.robust_order}, command noise {args.robust_noise * 1e9:.0f} nm, gain factors {factors}")
    res = robust_schedule(design, delta_max, factors, gain_schedule(params.get("plant_gain_schedule"), design.plant_gain),
                          eT_range=(args.robust_eT_lo, args.robust_eT_top), n=args.robust_rows, order=args.robust_order,
                          sigma_command=args.robust_noise)
    out = Path(args.out) if args.out else Path(args.scenario).resolve().parent / "tuned" / f"{name}.yaml"
    doc = yaml.safe_load(out.read_text()) if out.is_file() else dict(scenario=str(args.scenario))
    ctrl = doc.setdefault("controller", {})
    ctrl.setdefault("robust_schedules", {})[f"{fps:g}"] = res["rows"]
    ctrl.setdefault("robust_design", {})[f"{fps:g}"] = dict(
        latency=float(design.latency), sigma_command=float(args.robust_noise), order=int(args.robust_order),
        gain_factors=[min(factors), max(factors)], delta_max=float(delta_max))
    doc.setdefault("limits", {}).setdefault("robust_max_strain_rate", {})[f"{fps:g}"] = round(res["max_strain_rate"], 3)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(yaml.safe_dump(doc, sort_keys=False))
    print(f"  robust limit {res['max_strain_rate']:.2f} 1/s at {fps:g} fps; wrote {out}")
    return 0


def run(args) -> int:
    from cosim.units import parse_quantity

    if args.law not in ("all", "robust"):
        print(f"error: --law = {args.law[:20]}: all or robust", file=sys.stderr)
        return 2
    if not 0.0 < args.robust_eT_lo < args.robust_eT_top < 4.0 or not 2 <= args.robust_rows <= 100:
        print(f"error: --robust-eT-lo, --robust-eT-top, --robust-rows = {args.robust_eT_lo}, {args.robust_eT_top}, "
              f"{args.robust_rows}: 0 < LO < TOP < 4, 2 to 100 rows", file=sys.stderr)
        return 2
    if not 1 <= args.robust_order <= 8:
        print(f"error: --robust-order = {args.robust_order}: 1 to 8", file=sys.stderr)
        return 2
    try:
        design, name, params = design_from_scenario(Path(args.scenario), args.frame_rate, args.exposure)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    delta_max = parse_quantity(str(params.get("delta_max", "2 V")), "V")
    try:
        factors = tuple(float(v) for v in args.gain_factors.split(","))
    except ValueError:
        factors = ()
    if not factors or not all(0.0 < f < 10.0 for f in factors) or 1.0 not in factors:
        print(f"error: --gain-factors = {args.gain_factors[:40]}: positive numbers below 10, including 1")
        return 2
    if args.law == "robust":
        return _run_robust(args, design, name, params, delta_max, factors)
    print(f"tune-controller {name}: T = {design.frame_period * 1e3:.2f} ms, d = {design.latency * 1e3:.2f} ms, "
          f"G = {design.plant_gain * 1e6:.3g} um/V, tau_valve {design.tau_valve * 1e3:.3g} ms, "
          f"tau_hydraulic {design.tau_hydraulic * 1e3:.3g} ms, gain factors {factors}")
    from components.control.design_plant import gain_schedule
    res = tune(design, factors, delta_max=delta_max,
               gain_at=gain_schedule(params.get("plant_gain_schedule"), design.plant_gain))
    print(f"  highest holdable e (robust over the gain factors): PID {res['pid_max_strain_rate']:.1f} 1/s, "
          f"LQR {res['lqr_max_strain_rate']:.1f} 1/s, LQG {res['lqg_max_strain_rate']:.1f} 1/s")
    limits = []
    if not args.no_limits:
        print("  highest holdable strain rate vs frame rate (latency 1 frame, robust over gain factors):")
        print("    fps      PID    LQR    PID without lags (camera only)   P bound ln2*fps")
        for row in limits_vs_frame_rate(design, gain_factors=factors):
            limits.append({k: round(float(v), 3) for k, v in row.items()})
            print(f"    {row['frame_rate']:6.0f} {row['pid']:7.1f} {row['lqr']:7.1f} {row['pid_camera_only']:9.1f}"
                  f"                      {row['p_control_bound']:7.1f}")
    out = Path(args.out) if args.out else Path(args.scenario).resolve().parent / "tuned" / f"{name}.yaml"
    out.parent.mkdir(parents=True, exist_ok=True)
    doc = dict(
        scenario=str(args.scenario),
        design={k: float(getattr(design, k)) for k in ("frame_period", "latency", "plant_gain", "tau_valve", "valve_fn", "valve_zeta",
                                                       "tau_hydraulic", "sigma_meas", "q_position", "q_bias")},
        plant_gain_schedule=params.get("plant_gain_schedule") or [],
        gain_factors=list(factors),
        controller=dict(pid_schedule=res["pid_schedule"], lqr_x_ref=res["lqr_x_ref"], lqr_u_ref=res["lqr_u_ref"],
                        lqg_schedule=res["lqg_schedule"]),
        limits=dict(pid_max_strain_rate=round(res["pid_max_strain_rate"], 3),
                    lqg_max_strain_rate=round(res["lqg_max_strain_rate"], 3),
                    lqr_max_strain_rate=round(res["lqr_max_strain_rate"], 3), vs_frame_rate=limits))
    _keep_robust_keys(out, doc)
    out.write_text(yaml.safe_dump(doc, sort_keys=False))
    print(f"  wrote {out}")
    return 0


def _keep_robust_keys(out: Path, doc: dict) -> None:
    """Carry the robust law's keys of an existing tuned file into the LQG tuner's new one.

    ``--law robust`` owns ``controller.robust_schedules``, ``controller.robust_design`` (the
    latency, command noise and order each frame rate's rows were designed with), ``controller.robust_above`` (the
    scheduled law's switch) and ``limits.robust_max_strain_rate``; the LQG tuning rewrites the
    rest of the file and must not drop them."""
    if not out.is_file():
        return
    old = yaml.safe_load(out.read_text()) or {}
    for section, keys in (("controller", ("robust_schedules", "robust_design", "robust_above")), ("limits", ("robust_max_strain_rate",))):
        for key in keys:
            if key in (old.get(section) or {}):
                doc[section][key] = old[section][key]


def register_cli(subparsers) -> None:
    p = subparsers.add_parser("tune-controller", help="tune the tracker-controller on the linearised plant (CasADi)")
    p.add_argument("scenario", help="scenario YAML with a components.control.controller:TrackerController")
    p.add_argument("--frame-rate", type=float, default=None, help="override the camera frame rate [Hz]")
    p.add_argument("--exposure", type=float, default=None, help="override the camera's exposure [s] (the design "
                   "latency is the frame's age at actuation, latency - exposure / 2)")
    p.add_argument("--out", default=None, help="output YAML (default: scenarios/tuned/<name>.yaml)")
    p.add_argument("--no-limits", action="store_true", help="skip the frame-rate table")
    p.add_argument("--gain-factors", default=",".join(f"{f:g}" for f in GAIN_FACTORS),
                   help="true / model plant-gain factors every design must be stable for (comma-separated, "
                   "with 1): the uncertainty plus the device's own model error")
    p.add_argument("--law", default="all", help="all: PID, LQR, LQG (rewrites the file); robust: add the robust "
                   "law's schedule at this frame rate to the tuned YAML (the rest kept)")
    p.add_argument("--robust-eT-lo", type=float, default=0.1, help="robust schedule: lowest e T")
    p.add_argument("--robust-eT-top", type=float, default=0.87, help="robust schedule: highest e T")
    p.add_argument("--robust-order", type=int, default=3, help="robust law: order n of N and of D/(1 - lam)")
    p.add_argument("--robust-noise", type=float, default=0.1e-6, help="robust schedule: centroid noise [m] of the "
                   "command-limit constraint (0.1 um: 2.8x the rendered camera's measured 36 nm)")
    p.add_argument("--robust-rows", type=int, default=10, help="robust schedule: designs on the e grid (continuation "
                   "steps; more rows, smaller steps)")
    p.set_defaults(func=run)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="tune-controller")
    sub = ap.add_subparsers()
    register_cli(sub)
    args = ap.parse_args(["tune-controller", *(argv or [])])
    return args.func(args)


# ---------------------------------------------------------------------------------------
# a pure-numpy closed loop with the real TrackerController (saddle + lags + camera delay)
# ---------------------------------------------------------------------------------------
def simulate_linear_loop(controller, strain_rate: float, duration: float, *, plant_gain: float,
                         lags=(2e-3, 5e-3), latency: float | None = None, x0: float = 2e-6,
                         y0: float = 1e-6, offset: float = 0.0, sigma: float = 0.3e-6, seed: int = 0,
                         substeps: int = 8, fov_half_x: float = math.inf):
    """Drive ``controller`` with an exactly integrated linear plant; returns a dict of arrays.

    Plant: dx/dt = e (x - G a_n - offset), lag chain on delta = command_left - command_right,
    dy/dt = -e y; camera: the position at t_k - latency plus Gaussian noise (``sigma``, from
    a seeded generator), found while |x| < fov_half_x.  ``strain_rate`` may be a function of t
    (a ramp: the plant's e, and the e the controller is given, follow it frame by frame).
    """
    from components.control.design_plant import saddle_actuator_model, zoh

    rng = np.random.default_rng(seed)
    T = controller.sample_period
    d = T if latency is None else latency
    e_of = strain_rate if callable(strain_rate) else (lambda t: strain_rate)
    h = T / substeps
    A, _ = saddle_actuator_model(float(e_of(0.0)), plant_gain, lags)
    w = np.zeros(A.shape[0])
    w[0] = x0
    y = y0
    x_hist = []
    rec = {k: [] for k in ("t", "x", "y", "x_est", "delta", "phase", "lost", "loss_reason")}
    for k in range(int(round(duration / T))):
        tk = k * T
        if k == 0 or callable(strain_rate):
            e = float(e_of(tk))
            Phi, Gam = zoh(*saddle_actuator_model(e, plant_gain, lags), h)
            off_step = -(math.exp(e * h) - 1.0) * offset
        i = int(round((tk - d) / h))
        if 0 <= i < len(x_hist):
            xm, ym = x_hist[i]
            found = float(abs(xm) < fov_half_x)
        else:
            xm = ym = 0.0
            found = 0.0
        controller.set_inputs(dict(x_meas=xm + sigma * rng.standard_normal(),
                                   y_meas=ym + sigma * rng.standard_normal(), found=found,
                                   t_meas=tk - d, strain_rate=e))
        controller.do_step(tk, T)
        delta = controller.get_output("command_left") - controller.get_output("command_right")
        for _ in range(substeps):
            x_hist.append((w[0], y))
            w = Phi @ w + Gam[:, 0] * delta
            w[0] += off_step
            y *= math.exp(-e * h)
            if abs(w[0]) > 1.0:        # numerically gone: clamp far outside any field of view
                w[0] = math.copysign(1.0, w[0])
        for key, val in (("t", tk + T), ("x", w[0]), ("y", y), ("x_est", controller.get_output("x_est")),
                         ("delta", delta), ("phase", controller.get_output("phase")),
                         ("lost", controller.get_output("lost")),
                         ("loss_reason", controller.get_output("loss_reason"))):
            rec[key].append(val)
    return {k: np.array(v) for k, v in rec.items()}

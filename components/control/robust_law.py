"""A fixed-order robust controller for the delayed saddle: the ``robust`` law (issue 16).

Why outside the LQG family
--------------------------
The predictor LQG has three knobs (a weight, two filter intensities) and uses the model
gain in both the filter and the predictor; on the delayed saddle it holds the plant-gain
interval [0.82, 1.19] at e T = 0.83 (60 fps, 50 1/s), where a searched third-order
controller holds [0.7, 1.3] (scenarios/results/envelope/s8_noise_margin.py).  The ceiling
for ANY LTI controller is e T = 0.937 (:mod:`components.control.gain_margin_bound`).

Plant (the same model the LQG uses, :mod:`components.control.design_plant`)
-------------------------------------------------------------------------
Input s = G delta [m], the commanded stagnation-point displacement (G = d xs / d delta,
commissioned against e: the law works in s, so a change of G with the flow level is fed
forward as 1/G); output y_k = x(t_k - d), the position the frame arriving at t_k shows.
The saddle dx/dt = e (x - a_n - b), the valve/hydraulic lag chain a, ZOH and the latency d,
sampled exactly (:func:`components.control.gain_margin_bound.sampled_plant`):
P(lam) = n_P(lam) / d_P(lam) in lam = 1/z, d_P(0) = 1.

Controller
----------
    D(lam) s_k = -N(lam) y_k,    D = (1 - lam)(1 + a_1 lam + .. + a_n lam^n),
                                 N = c_0 + c_1 lam + .. + c_n lam^n,

(lam the one-frame delay; the order n, 3 by default, is that of a row's coefficients
(c_0..c_n, a_1..a_n), 2 n + 1 of them; a design of order n padded with zeros is the same
controller at order n + 1).  The factor (1 - lam) is integral action: the unknown
stagnation offset b (xs = a_n + b) is trimmed to zero position error.  For a true gain
k x the model's the closed-loop characteristic polynomial is chi_k = d_P D + k n_P N; the
loop is stable iff chi_k has no root in the closed unit disk of lam.

Design (:func:`design`): minimise the worst noise gain ||T_k||_2 over k = k_lo, 1, k_hi
(T_k = kPC/(1 + kPC): the position RMS per unit of white centroid noise with the true gain
k x the model's, sigma_x = sigma ||T_k||_2; at k = 1 alone the optimum sits with lightly
damped poles at the interval's ends, 6 um RMS at k = 0.7 in a 0.3 um noise linear loop at
e T 0.75, 1.5 um at k = 1) subject to

* robust stability: the spectral radius (largest |z| root) of chi_k below ``rho`` (0.99) for every
  k of a grid on [k_lo, k_hi] (default 0.7..1.3, 25 points), and the design's exact interval,
  from the unit-circle crossings (:func:`gain_interval`), containing [k_lo, k_hi];
* the command limit: 3 sigma ||C/(1+kPC)||_2 / |G| below delta_max (worst k) (noise alone must not
  saturate the command), sigma the centroid noise ``sigma_command`` (``cosim tune-controller
  --robust-noise``: 0.1 um, 2.8x the 36 nm the rendered camera's contour centre measures at
  60 fps, scenarios/results/measurement/s11e_centre_noise.md).

Search: scipy Nelder-Mead on the penalised cost (infeasible designs cost 100 + the worst
radius, so the search first finds a robustly stable one), restarted from its end, multi-start
(``starts`` random perturbations of the best; one when continuing from a feasible design) and
by continuation in e T: each e starts from the design at the previous e (from a low-e PI start),
and where that is infeasible the step is halved and retried (:func:`schedule`).  Why not CasADi/IPOPT: the constraint is
a spectral radius of polynomials of degree ~9 (non-smooth where roots coalesce, which is
where the minimax optimum sits); derivative-free search over 2 n + 1 (7 at order 3) coefficients at ~1 ms per
evaluation is cheap and does not need smooth constraints.  The search is local: the result
is an upper bound on this order's least noise gain.

Anti-windup (the command limit): the law is run as a recursion on the histories of the
measured y and of the APPLIED (clipped) s,

    s_k = -sum_{i=0..n} c_i y_{k-i} - sum_{i=1..n+1} d_i s^sat_{k-i},

(d_i the coefficients of D).  Unsaturated it is the linear controller; saturated, its
output is a fixed linear combination of the last few measured positions and applied
commands, all bounded, so there is no state that can wind up (Astrom's anti-windup with
the observer polynomial 1; Astrom & Wittenmark, "Computer-Controlled Systems", sec. 9.4).

Scheduling on e: designs on a log grid of e (continuation), the coefficients
interpolated linearly in log e between rows (:func:`coefficients_at`); interpolation of
coefficients does not by itself keep stability, so the interpolated design is checked at
every interval's log-midpoint for the gain interval and a row is inserted where it fails
(:func:`schedule`).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.polynomial import polynomial as npoly
from scipy.optimize import minimize

from components.control.design_plant import PlantDesign, saddle_actuator_model

ORDER = 3        # c_0..c_3, a_1..a_3 (besides the integrator)
TH = np.exp(1j * np.linspace(0.0, math.pi, 4001))


def plant_polynomials(design: PlantDesign) -> tuple[np.ndarray, np.ndarray]:
    """(n_P, d_P) ascending in lam of s -> y (G = 1: s in metres), d_P(0) = 1."""
    from scipy.signal import ss2tf        # design-time only: the controller's import stays light

    from components.control.gain_margin_bound import sampled_plant

    A, B = saddle_actuator_model(design.strain_rate, 1.0, design.lags)
    F, Gu, H = sampled_plant(A, B, design.frame_period, design.latency)
    num, den = ss2tf(F, Gu, H, np.zeros((1, 1)))
    num, den = np.real(num[0]), np.real(den)       # descending in z = ascending in lam
    num[np.abs(num) < 1e-12 * np.max(np.abs(num))] = 0.0
    return num / den[0], den / den[0]


def controller_polynomials(p) -> tuple[np.ndarray, np.ndarray]:
    """(N, D) ascending in lam from p = (c_0..c_n, a_1..a_n)."""
    p = np.asarray(p, float)
    n = (len(p) - 1) // 2
    N = p[:n + 1]
    D = np.convolve([1.0, -1.0], np.concatenate([[1.0], p[n + 1:]]))     # untrimmed: len n + 2 at every e
    return N, D


def characteristic(plant, p, k: float = 1.0) -> np.ndarray:
    nP, dP = plant
    N, D = controller_polynomials(p)
    return npoly.polyadd(npoly.polymul(dP, D), k * npoly.polymul(nP, N))


def radius(plant, p, k: float = 1.0) -> float:
    """Largest |z| of the closed-loop poles (z = 1/lam roots of chi_k)."""
    return float(radii(plant, p, [k])[0])


def _h2(num, den, n: int = 600) -> float:
    """||num/den||_2 in lam (den(0) = 1) from the first n samples of the impulse response
    (the designs' poles are within rho = 0.99: the energy left after 600 samples is 0.99^1200 = 6e-6 of the first's)."""
    from scipy.signal import lfilter

    m = max(len(num), len(den))
    imp = np.zeros(n)
    imp[0] = 1.0
    return float(math.sqrt(np.sum(lfilter(np.pad(num, (0, m - len(num))), np.pad(den, (0, m - len(den))), imp) ** 2)))


def radii(plant, p, ks) -> np.ndarray:
    """radius for every k of ks (one batched eigenvalue call on the companion matrices)."""
    nP, dP = plant
    N, D = controller_polynomials(p)
    a, b = npoly.polymul(dP, D), npoly.polymul(nP, N)
    m = max(len(a), len(b))
    a, b = np.pad(a, (0, m - len(a))), np.pad(b, (0, m - len(b)))
    c = a[None, :] + np.asarray(ks, float)[:, None] * b[None, :]      # ascending in lam
    c = c / c[:, :1]
    n = m - 1
    comp = np.zeros((len(ks), n, n))
    comp[:, 0, :] = -c[:, 1:]
    comp[:, 1:, :-1] = np.eye(n - 1)
    return np.max(np.abs(np.linalg.eigvals(comp)), axis=1)


def noise_gains(plant, p, k: float = 1.0) -> tuple[float, float]:
    """(||T_k||_2, ||C/(1+kPC)||_2), T_k = kPC/(1+kPC): the position and command (s, metres)
    RMS per unit centroid noise with the true gain k x the model's."""
    nP, dP = plant
    N, D = controller_polynomials(p)
    chi = characteristic(plant, p, k)
    return _h2(k * npoly.polymul(nP, N), chi), _h2(npoly.polymul(dP, N), chi)


def gain_interval(plant, p) -> tuple[float, float]:
    """[k_lo, k_hi] around 1 of the true/model gain factors the loop is stable for (from the
    unit-circle crossings of chi_k = d_P D + k n_P N); (nan, nan) if unstable at k = 1."""
    if radius(plant, p) >= 1.0:
        return math.nan, math.nan
    nP, dP = plant
    N, D = controller_polynomials(p)
    ratio = npoly.polyval(TH, npoly.polymul(dP, D)) / npoly.polyval(TH, npoly.polymul(nP, N))
    im = ratio.imag
    cross = np.nonzero(np.sign(im[:-1]) != np.sign(im[1:]))[0]
    w = im[cross] / (im[cross] - im[cross + 1])
    ks = np.concatenate([-(ratio.real[cross] * (1 - w) + ratio.real[cross + 1] * w), -ratio.real[[0, -1]]])
    return (max((float(k) for k in ks if 0.0 < k < 1.0), default=0.0),
            min((float(k) for k in ks if k > 1.0), default=math.inf))


def pi_start(eT: float, order: int = ORDER) -> np.ndarray:
    """A PI start that holds a small e T: s = (kp + ki/(1 - lam)) y (C = -that), no extra poles."""
    kp, ki = 1.2, 0.1 * eT
    p = np.zeros(2 * order + 1)
    p[:2] = kp + ki, -kp
    return -p     # s = +(..) y: the saddle needs s beyond x


def design(d: PlantDesign, delta_max: float, k_range=(0.7, 1.3), rho: float = 0.99, init=None,
           starts: int = 2, seed: int = 0, order: int = ORDER, sigma_command: float | None = None,
           n_k: int = 25, maxfev: int = 3000, latencies=(), strain_rate_ratios=()) -> dict:
    """The least-noise robust controller at one e (see the module docstring); ``init`` of a
    lower order is padded with zeros (the same controller) to ``order``.

    ``sigma_command``: the centroid noise of the command-limit constraint [m] (default
    d.sigma_meas); ``n_k``: points of the stability grid on k_range.  Search: Nelder-Mead
    from ``init`` (or the PI start), restarted once from its end (a restarted simplex leaves
    the collapsed one's stall), then ``starts`` random perturbations of the best (one when
    ``init`` gives a feasible design).  ``feasible``: stable on the grid with radius < rho AND
    the exact interval (:func:`gain_interval`) contains k_range.

    ``latencies``: further delays [s] the loop must be robustly stable at too (the same grid,
    radius and interval conditions on each; the noise gains are d.latency's): the device's
    actuation delay is not one number (the valves' DAC latches a frame's command up to one DAC
    period after the frame instant).  ``strain_rate_ratios``: likewise for plants whose e is
    r x d.strain_rate (the law runs the row at its estimate while the cell's e moves with the
    pumps' pulses and the differential command)."""
    plant = plant_polynomials(d)
    plants = ([plant] + [plant_polynomials(d.with_(latency=float(L))) for L in latencies]
              + [plant_polynomials(d.with_(strain_rate=float(r) * d.strain_rate)) for r in strain_rate_ratios])
    ks = np.linspace(k_range[0], k_range[1], n_k)
    G = abs(d.plant_gain)
    sigma_c = d.sigma_meas if sigma_command is None else sigma_command

    def worst_gains(p):
        g = [noise_gains(plant, p, k) for k in (k_range[0], 1.0, k_range[1])]
        return max(v[0] for v in g), max(v[1] for v in g)

    def worst_radius(p):
        return max(float(np.max(radii(q, p, ks))) for q in plants)

    def cost(p):
        worst = worst_radius(p)
        if worst >= rho:
            return 100.0 + worst
        gx, gs = worst_gains(p)
        excess = max(0.0, 3.0 * sigma_c * gs / G / delta_max - 1.0)
        return math.log(gx) + 10.0 * excess

    p0 = pi_start(d.strain_rate * d.frame_period, order) if init is None else pad(init, order)
    nm = dict(method="Nelder-Mead", options=dict(maxfev=maxfev, xatol=1e-7, fatol=1e-8, adaptive=True))
    best = minimize(cost, p0, **nm)
    r = minimize(cost, best.x, **nm)
    if r.fun < best.fun:
        best = r
    rng = np.random.default_rng(seed)
    for _ in range(starts if init is None or best.fun >= 100.0 else 1):
        r = minimize(cost, best.x * (1.0 + 0.1 * rng.standard_normal(best.x.size)), **nm)
        if r.fun < best.fun:
            best = r
    p = best.x
    gx, gs = worst_gains(p)
    ivs = [gain_interval(q, p) for q in plants]
    k1, k2 = ((math.nan, math.nan) if any(math.isnan(v[0]) for v in ivs)
              else (max(v[0] for v in ivs), min(v[1] for v in ivs)))
    return dict(coefficients=[float(v) for v in p],
                feasible=bool(best.fun < 100.0 and k1 <= k_range[0] and k2 >= k_range[1]),
                radius=worst_radius(p), noise_gain=gx,
                x_rms=sigma_c * gx, u_rms=sigma_c * gs / G,
                gain_interval=[round(k1, 4), round(k2, 4)])


def pad(p, order: int) -> np.ndarray:
    """p of order n <= order as the same controller at ``order`` (zero coefficients appended)."""
    p = np.asarray(p, float)
    n = (len(p) - 1) // 2
    return np.concatenate([p[:n + 1], np.zeros(order - n), p[n + 1:], np.zeros(order - n)])


def coefficients_at(rows, e: float) -> np.ndarray:
    """The schedule's coefficients at e: linear in log e between rows, clamped at the ends."""
    return RobustLaw(rows).coefficients(e)


def interval_at(d: PlantDesign, rows) -> tuple[float, float]:
    """Gain interval of the interpolated design the controller runs at d.strain_rate."""
    return gain_interval(plant_polynomials(d), coefficients_at(rows, d.strain_rate))


def schedule(d: PlantDesign, delta_max: float, e_lo: float, e_top: float, n: int = 14, gain_at=None,
             k_range=(0.7, 1.3), log=print, depth: int = 3, order: int = ORDER, sigma_command: float | None = None,
             halvings: int = 5) -> list:
    """Designs from e_lo to e_top by continuation in e (plant gain ``gain_at(e)``): steps of
    (e_top - e_lo) / (n - 1), each design started from the previous row's; where the design
    at the next e is not feasible (:func:`design`: robustly stable on k_range, its exact
    interval containing it) the step is halved and the e retried from the last feasible row,
    up to ``halvings`` times, after which the grid ends at that row (the top the search
    reaches); after a feasible step the step grows back by 1.5x.  Then rows are inserted where
    the interpolated design's gain interval misses k_range at an interval's log-midpoint
    (``depth`` passes, each new row started from the interval's lower row and kept only if
    feasible)."""
    at = lambda e: d.with_(strain_rate=float(e), plant_gain=(gain_at(e) if gain_at else d.plant_gain))

    def row(e, init):
        r = design(at(e), delta_max, k_range, init=init, order=order, sigma_command=sigma_command)
        log(f"  robust e = {e:8.2f} 1/s (e T {e * d.frame_period:.3f}): noise gain {r['noise_gain']:.3f}, "
            f"gain interval {r['gain_interval']}, u_rms {r['u_rms']:.3g} V, feasible {r['feasible']}")
        return dict(strain_rate=round(float(e), 4), **r)

    step0 = (e_top - e_lo) / max(n - 1, 1)
    rows, step, e = [], step0, e_lo
    while True:
        r = row(e, rows[-1]["coefficients"] if rows else None)
        if r["feasible"]:
            rows.append(r)
            if e >= e_top:
                break
            step = min(step0, 1.5 * step)
            e = min(e + step, e_top)
            continue
        if not rows or step < step0 / 2 ** (halvings - 0.5):
            log(f"  robust e = {e:8.2f} 1/s: no feasible design {step:.3g} 1/s above the last row: grid ends")
            break
        step *= 0.5
        e = rows[-1]["strain_rate"] + step
    for _ in range(depth):
        added = []
        for lo, hi in zip(rows[:-1], rows[1:]):
            e_mid = math.sqrt(lo["strain_rate"] * hi["strain_rate"])
            k1, k2 = interval_at(at(e_mid), rows)
            if not (k1 <= k_range[0] and k2 >= k_range[1]):
                log(f"  robust e = {e_mid:8.2f} 1/s: interpolated interval [{k1:.3f}, {k2:.3f}]: row added")
                r = row(e_mid, lo["coefficients"])
                if r["feasible"]:
                    added.append(r)
        if not added:
            break
        rows = sorted(rows + added, key=lambda r: r["strain_rate"])
    return rows


def robust_top(d: PlantDesign, rows, k_range=(0.7, 1.3), gain_at=None) -> float:
    """The schedule's robust limit: the highest row e such that every row up to it is feasible
    and the interpolated design at every log-midpoint below it holds k_range."""
    at = lambda e: d.with_(strain_rate=float(e), plant_gain=(gain_at(e) if gain_at else d.plant_gain))
    rows = sorted(rows, key=lambda r: r["strain_rate"])
    top = 0.0
    for i, r in enumerate(rows):
        if not r["feasible"]:
            break
        if i:
            k1, k2 = interval_at(at(math.sqrt(rows[i - 1]["strain_rate"] * r["strain_rate"])), rows)
            if not (k1 <= k_range[0] and k2 >= k_range[1]):
                break
        top = r["strain_rate"]
    return top


class RobustLaw:
    """The scheduled controller run as the anti-windup recursion of the module docstring.

    ``command(y, e, s_last)`` takes the position y_k the frame shows and returns the raw
    s_k [m] (the caller divides by G, clips to +-delta_max and hands the applied G delta to
    ``applied``); the histories start at the first call, y filled with y_k and s with
    ``s_last`` (the command held then); ``observe`` keeps them without forming the command;
    ``reset`` drops them (control off)."""

    def __init__(self, rows):
        rows = sorted(rows, key=lambda r: float(r["strain_rate"]))
        self.log_e = np.log([float(r["strain_rate"]) for r in rows])
        sizes = [len(r["coefficients"]) for r in rows]
        if not sizes or min(sizes) < 3 or any(m % 2 == 0 for m in sizes):
            raise ValueError(f"rows need 2 n + 1 coefficients (c_0..c_n, a_1..a_n), not {sizes}")
        order = (max(sizes) - 1) // 2
        self.table = np.array([pad(r["coefficients"], order) for r in rows], float)
        self.reset()

    def reset(self):
        self.y = None      # y_k, y_{k-1}, .. (newest first)
        self.s = None      # applied s_{k-1}, s_{k-2}, ..

    def coefficients(self, e: float) -> np.ndarray:
        x = math.log(max(e, 1e-9))
        return np.array([np.interp(x, self.log_e, col) for col in self.table.T])

    def observe(self, y: float, s_last: float) -> None:
        """Enter y_k in the histories without forming the command (the scheduled law keeps them
        while the LQG is in control: bumpless transfer).  The first call fills y with y_k and
        s with ``s_last``; both hold n + 1 values (N's c_0..c_n, D's d_1..d_{n+1})."""
        if self.y is None:
            n1 = (self.table.shape[1] + 1) // 2
            self.y = np.full(n1, float(y))
            self.s = np.full(n1, float(s_last))
        else:
            self.y = np.concatenate(([y], self.y[:-1]))

    def command(self, y: float, e: float, s_last: float) -> float:
        self.observe(y, s_last)
        N, D = controller_polynomials(self.coefficients(e))
        return float(-(N @ self.y) - D[1:] @ self.s)

    def applied(self, s: float):
        self.s = np.concatenate(([s], self.s[:-1]))

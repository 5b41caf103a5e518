r"""Reduced cell model: an ODE for the shape of a 2D elastic cell in a linear flow.

Physics (thesis ch. 3, appendix D; DESIGN.md sec. 4 "Cell")
-----------------------------------------------------------
The cell is a 2D incompressible neo-Hookean disk (radius R, shear modulus G,
tau = G (B - I), det F = 1) suspended in a Newtonian fluid of viscosity eta, in the planar
extensional flow of the cross-slot stagnation point, u = e (x, -y) (extension along the
outlet axis x, CONTRIBUTING.md conventions), optionally with a vorticity omega.

Small-deformation analysis (exact at first order; derived here, checked independently in
tests/test_cell_reduced.py and against the FEM in tests/test_cell_fem.py):

1. Stokes flow past a *fixed* cylinder r = R in the strain u = E x, E = e diag(1, -1):
   stream function psi = (e/2) (r^2 - R^2)^2 / r^2 sin 2theta (no slip, psi -> e x y).
   On r = R: sigma_rr = -p = 4 eta e cos 2theta, sigma_rtheta = eta du_theta/dr =
   -4 eta e sin 2theta, i.e. the traction is exactly t = (4 eta E) . n -- twice the
   undisturbed fluid stress 2 eta E (the 2D analogue of the sphere's 5/2, Jeffery 1922;
   Batchelor 1970).
2. If the boundary moves with the homogeneous strain rate  dEps/dt . x, the disturbance is
   the rigid one for the far field (E - dEps/dt) plus the exact uniform flow dEps/dt . x,
   so t = (4 eta E - 2 eta dEps/dt) . n: still a uniform-stress traction.
3. A uniform-stress traction S . n on a disk is carried by a homogeneous stress S inside;
   for a linear incompressible solid 2 G Eps = S (deviatoric part, the pressure is free).

Hence the exact linear (Kelvin-Voigt-like) law  G Eps + eta dEps/dt = 2 eta E:
relaxation time tau = eta / G and steady deformation D = Eps_xx = 2 eta e / G = 2 Ca,
**dD/dCa = 2 at Ca -> 0** (Ca = eta e / G).  This is the small-deformation slope; the
FEM reproduces it (tests/test_cell_fem.py).

Large deformation (the reduced ODE)
-----------------------------------
The shape is the ellipse of a homogeneous isochoric stretch: semi-axes a = R e^s,
b = R e^-s (pi a b = pi R^2), principal axis at angle phi.  The state is the deviatoric
log-stretch (Hencky) tensor h = s (cos 2phi, sin 2phi); D = (a - b)/(a + b) = tanh s.
Its evolution, which reduces to the exact linear law above for s -> 0, is

    dh/dt = omega J h + (1/m(s)) [ 2 e_hat - Sigma(s) / eta * h / s ],
    Sigma(s) = G sinh(2s)/2 (1 + k1 s^2)/(1 + k2 s^2) + Gamma P'(s) / (4 pi R^2),
    m(s) = 1 + m1 s^2,

with e_hat = (E_xx, E_xy) = (e, 0) and J the rotation by 90 deg (the corotational term
W h - h W of a Jeffery/Maffettone-Minale-type model, rotating the shape at omega/2).
G sinh(2s)/2 is (1/4) dW/ds for the neo-Hookean energy of the homogeneous stretch,
W = G (cosh 2s - 1); the fluid side is the fixed-cylinder traction 4 eta E.  The
factor (1 + k1 s^2)/(1 + k2 s^2) (steady large-deformation curve) and m(s) (relaxation
rate at finite deformation) correct what the homogeneous / circular-cylinder
assumptions miss; they are fitted to the full model by ``cosim fit-reduced-cell``
(components/cell/curve.py) and read from components/data/reduced_cell_calibration.json.
Without that file (or with ``calibration: none``) k1 = k2 = m1 = 0.
Finding of the calibration: the full FSI model gives D = 2 Ca to within 0.3 % up to
D = 0.5 (linear far beyond the small-deformation range), whereas the uncalibrated
ellipse model bends down (D = 0.41 at Ca = 0.25).  Beyond D = 0.55 (S_CLAMP) the factor
is frozen: an extrapolation, outside the calibrated range.

The cortical tension Gamma (thesis 3.9, appendix D: ~0.03 mN/m) enters through the
perimeter energy Gamma P(s) of the ellipse (Ramanujan's perimeter formula), a
Rayleigh-Ritz estimate restricted to elliptical shapes: at small s it adds
3 Gamma / (4 R) to G.  It is optional (default 0); the FEM has no tension.

Steady state: Sigma(s) = 2 eta e (m drops out).

Integration
-----------
The relaxation time eta/G is ~3 us for a fibroblast in water, so the update must be
stable at any macro step.  Over a step the coefficients are frozen at the end-of-step
deformation sigma, alpha = Sigma(sigma)/(eta sigma m(sigma)), beta = 2/m(sigma); the
frozen linear ODE dh/dt = beta e_hat - (alpha - omega J) h is solved exactly
(exponential times a rotation), and sigma is found as the root of |h(dt; sigma)| = sigma
(Illinois bracketing).  This is exact for the linear model at any dt, returns the exact
nonlinear steady state for dt >> tau (L-stable), and is first-order accurate in the
coefficient variation otherwise.  The inputs are taken at the step midpoint (u + du dt/2).

Geometry: disk or sphere (``geometry``)
---------------------------------------
The law above is the 2D disk's: dD/dCa = k with k = 2 (fixed-cylinder traction 4 eta E).
For a 3D sphere the fixed-particle traction in a strain is 5 eta E (Jeffery 1922,
Batchelor 1970: the stresslet 20/3 pi a^3 eta E, i.e. 5/2 times the undisturbed fluid stress
2 eta E), so the driving term 2 e_hat becomes k e_hat with k = 5/2 and D = (5/2) Ca at small
Ca.  The disk (k = 2) is what the 2D FSI model of the thesis (ch. 3) and components/cell/fsi.py
compute and what the calibration k1, k2, m1 was fitted to; the sphere is the real cell in a
channel deeper than it is wide (R << H), with the disk's large-deformation factor and
relaxation kept (not calibrated in 3D: ``geometry: sphere`` is a small-deformation model,
which is all the 1e-4 .. 1e-2 deformations of cells in water and viscous buffers need).

Finite size (``channel_width`` W, F = R/W)
------------------------------------------
The chip gives the strain rate e of the empty cross slot; a cell of finite size in it
deforms more than 2 Ca: the full FSI model in the cross slot of sec. 3.7 gives D/(De F)
rising by 1.0 % at F = 0.05, 3.9 % at F = 0.1 and 14.7 % at F = 0.2 relative to F -> 0
(components/data/finite_size_factor.json).  The walls' reflection of the cell's stresslet
decays as (R/W)^2, so the factor is taken as the [1/1] Pade form in F^2,

    f(F) = 1 + c F^2 / (1 + d F^2),   c, d fitted to the FSI points (least squares),

multiplying the driving term.  It is the 2D FSI's and applies to the disk; for the sphere it
is used as an estimate (the 3D wall correction is not measured).  W = 0 switches it off.

Resting shape and rotation (``D_rest``, ``angle_rest``)
------------------------------------------------------
Real cells are not round at rest (D_0 ~ 0.02-0.05).  The stress-free shape is the ellipse of
log-stretch h_r = s_r (cos 2phi_r, sin 2phi_r), tanh s_r = D_rest, and the shape is
h = h_r + h_flow (superposition of the small deformations; error O(D_rest |h_flow|)), h_flow the
ODE above.  The deformations are tiny, so the resting ellipse turns like a rigid ellipse in a
linear flow (Jeffery 1922; Bretherton 1962 for the 2D elliptic cylinder):

    dphi_r/dt = omega / 2 - lambda e sin 2phi_r,   lambda = (r^2 - 1)/(r^2 + 1) = 2 D_r/(1 + D_r^2),

r = a/b; for held e this is exact, tan phi_r(t) = tan phi_r(0) exp(-2 lambda e t): the cell turns
its long axis towards the outlet axis at ~2 D_0 e (e.g. 3 rad/s at D_0 = 0.03, e = 50 1/s),
so its signed D along x changes by up to 2 D_0 without any deformation; the rotation-invariant
|h| (the unsigned D) does not.  Vorticity is added by operator splitting (first order).

Continuous form (hybrid and monolithic masters)
-----------------------------------------------
The same equations as an ODE with states X = (h_x, h_y, phi_r) (``derivatives``/``outputs``,
one CasADi expression, ``casadi_form``): dh/dt as above with the coefficients at the current
|h| (not frozen over a step), dphi_r/dt = omega/2 - lambda e sin 2phi_r.  The hybrid master
integrates it with the chip's states by its implicit solver (the relaxation time eta/G ~ 3 us
is stiff; Radau is L-stable); ``do_step`` keeps the exact frozen-coefficient update above.

Assumptions: massless cell, Stokes flow, homogeneous (elliptical) deformation, the cell at
the stagnation point (walls only through f(F)).
"""
from __future__ import annotations

import json
import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import yaml

from cosim.component import ContinuousComponent, ParameterError
from cosim.variables import input, output, parameter

DATA = Path(__file__).resolve().parents[1] / "data"
CATALOGUE = DATA / "cell_types.yaml"
CALIBRATION = DATA / "reduced_cell_calibration.json"

#: small-deformation slope dD/dCa of an incompressible elastic disk (2D) and sphere (3D)
SLOPE_2D = 2.0
SLOPE_3D = 2.5
FINITE_SIZE = DATA / "finite_size_factor.json"


@lru_cache(maxsize=None)
def finite_size_coefficients() -> tuple[float, float]:
    """(c, d) of f(F) = 1 + c F^2 / (1 + d F^2), least squares on the FSI points."""
    from scipy.optimize import least_squares
    pts = json.loads(FINITE_SIZE.read_text())["points"]
    F = np.array([p["F"] for p in pts])
    rise = np.array([p["rise"] for p in pts])
    fit = least_squares(lambda q: q[0] * F ** 2 / (1 + q[1] * F ** 2) - rise, [4.0, 0.0])
    return float(fit.x[0]), float(fit.x[1])


def finite_size_factor(F: float) -> float:
    """f(F) = D / (2 Ca) of a cell of R/W = F relative to F -> 0 (module docstring)."""
    if F <= 0.0:
        return 1.0
    c, d = finite_size_coefficients()
    return 1.0 + c * F * F / (1.0 + d * F * F)


def axis_deformation(a: float, b: float, angle: float) -> float:
    """Signed Taylor deformation along the flow axes, D_x = (X - Y)/(X + Y) (thesis 3.5).

    X = sqrt(a^2 cos^2 angle + b^2 sin^2 angle) and Y (sin <-> cos) are the half-extents of
    the ellipse (semi-axes a, b, major axis at ``angle`` from x) along the outlet axis x and
    the inlet axis y: D_x = D for a cell stretched along x, -D across it, D cos 2 angle
    to O(D^3) otherwise."""
    c2, s2 = math.cos(angle) ** 2, math.sin(angle) ** 2
    X = math.sqrt(a * a * c2 + b * b * s2)
    Y = math.sqrt(a * a * s2 + b * b * c2)
    return (X - Y) / (X + Y)


@lru_cache(maxsize=None)
def cell_types() -> dict:
    """The catalogue components/data/cell_types.yaml (``cell_types`` mapping)."""
    with open(CATALOGUE) as fh:
        return yaml.safe_load(fh)["cell_types"]


def radius_and_modulus(p) -> tuple[float, float]:
    """R and G of a cell model's parameters ``p``: given values, else the catalogue's ``cell_type``."""
    types = cell_types()
    if p.cell_type not in types:
        raise ParameterError("cell_type", p.cell_type, f"unknown cell type; known: {sorted(types)}")
    ct = types[p.cell_type]
    R = float(ct["R"]) if math.isnan(p.R) else p.R
    G = float(ct["G"]) if math.isnan(p.G) else p.G
    if R <= 0 or G <= 0:
        raise ParameterError("G" if G <= 0 else "R", G if G <= 0 else R, "R and G must be > 0")
    return R, G


def load_calibration(path: Path | str | None = None) -> dict:
    """Calibrated coefficients {k1, k2, m1, ...}; zeros when there is no calibration file."""
    path = Path(path) if path else CALIBRATION
    coeffs = {"k1": 0.0, "k2": 0.0, "m1": 0.0}
    if path.exists():
        with open(path) as fh:
            data = json.load(fh)
        coeffs.update({k: float(data["coefficients"][k]) for k in ("k1", "k2", "m1")})
    return coeffs


def perimeter_slope(s: float) -> float:
    """d/ds of Ramanujan's perimeter / R of the ellipse a = R e^s, b = R e^-s."""
    # P/R = pi (6 cosh s - sqrt(6 cosh 2s + 10))
    return math.pi * (6.0 * math.sinh(s) - 6.0 * math.sinh(2 * s) / math.sqrt(6.0 * math.cosh(2 * s) + 10.0))


#: the calibration factor is held constant beyond the calibrated deformation (D = 0.55)
S_CLAMP = math.atanh(0.55)


def elastic_stress(s: float, G: float, k1: float = 0.0, k2: float = 0.0,
                   Gamma: float = 0.0, R: float = 1.0) -> float:
    """Sigma(s): the restoring stress balancing 2 eta e at steady state (Pa).

    The factor (1 + k1 s^2)/(1 + k2 s^2) is evaluated at min(s, S_CLAMP) so that the
    extrapolation beyond the calibrated range (full model converged up to D ~ 0.5) stays
    the neo-Hookean stiffening law, monotone."""
    s2 = min(s, S_CLAMP) ** 2
    sig = G * 0.5 * math.sinh(2.0 * s) * (1.0 + k1 * s2) / (1.0 + k2 * s2)
    if Gamma:
        sig += Gamma * perimeter_slope(s) / (4.0 * math.pi * R)
    return sig


def steady_D(Ca, k1: float = 0.0, k2: float = 0.0, gamma_ratio: float = 0.0,
             slope: float = SLOPE_2D):
    """Steady D(Ca) of the reduced model (Ca = eta e / G; gamma_ratio = Gamma/(G R);
    slope = k f(F), the driving coefficient)."""
    from scipy.optimize import brentq
    out = []
    for ca in np.atleast_1d(np.asarray(Ca, float)):
        target = slope * abs(ca)
        if target == 0.0:
            out.append(0.0)
            continue
        f = lambda s: elastic_stress(s, 1.0, k1, k2, gamma_ratio, 1.0) - target  # noqa: E731
        hi = 0.5
        while f(hi) < 0:
            hi *= 2.0
            if hi > 20.0:  # a (mis)calibration with no steady state: D -> 1
                break
        if f(hi) < 0:
            out.append(math.copysign(1.0, ca))
            continue
        out.append(math.copysign(math.tanh(brentq(f, 0.0, hi, xtol=1e-14)), ca))
    out = np.array(out)
    return out if np.ndim(Ca) else float(out[0])


class ReducedCell(ContinuousComponent):
    """Shape ODE of a 2D neo-Hookean cell at the stagnation point (module docstring)."""

    states = ("h_x", "h_y", "phi_rest")
    not_state = ("_form",)

    variables = (
        parameter("cell_type", "", "fibroblast_3T3", "catalogue entry (components/data/cell_types.yaml) "
                  "giving R, G when those are not set", type="string"),
        parameter("R", "m", math.nan, "undeformed cell radius (nan: from cell_type)", min=1e-7, max=1e-4),
        parameter("G", "Pa", math.nan, "shear modulus (nan: from cell_type)", min=1e-3, max=1e7),
        parameter("eta", "Pa*s", 1.0e-3, "viscosity of the suspending fluid (thesis 3.6)", min=1e-4, max=100.0),
        parameter("Gamma", "N/m", 0.0, "cortical tension (appendix D: ~3e-5 N/m); 0 = none", min=0.0, max=0.1),
        parameter("calibration", "", "default", "'default' (reduced_cell_calibration.json if it "
                  "exists), 'none' (k1 = k2 = m1 = 0), or a path to a calibration json", type="string"),
        parameter("k1", "1", math.nan, "large-deformation coefficient (nan: from calibration)", min=-100.0, max=100.0),
        parameter("k2", "1", math.nan, "large-deformation coefficient (nan: from calibration)", min=-100.0, max=100.0),
        parameter("m1", "1", math.nan, "mobility coefficient m(s) = 1 + m1 s^2 (nan: from calibration)", min=-100.0, max=100.0),
        parameter("D0", "1", 0.0, "initial flow deformation (along x)", min=-0.999, max=0.999),
        parameter("geometry", "", "disk", "disk (2D, dD/dCa = 2) or sphere (3D, 5/2)", type="string"),
        parameter("channel_width", "m", 0.0, "cross-slot width W for the finite-size factor f(R/W) "
                  "(0 = unbounded)", min=0.0, max=5e-3),
        parameter("D_rest", "1", 0.0, "resting asphericity D_0 of the stress-free shape", min=0.0, max=0.5),
        parameter("angle_rest", "rad", 0.0, "initial angle of the resting shape's long axis from x", min=-6.3, max=6.3),
        input("strain_rate", "1/s", 0.0, "local extension rate e of u = e (x, -y)"),
        input("vorticity", "1/s", 0.0, "local vorticity omega = dv/dx - du/dy"),
        output("D", "1", 0.0, "Taylor deformation (a - b)/(a + b)"),
        output("angle", "rad", 0.0, "angle of the major axis from x"),
        output("a", "m", 0.0, "major semi-axis of the area-equivalent ellipse"),
        output("b", "m", 0.0, "minor semi-axis (pi a b = pi R^2)"),
        output("D_x", "1", 0.0, "signed Taylor deformation (X - Y)/(X + Y) along the flow axes"),
    )

    def setup(self):
        p = self.p
        self.R, self.G = radius_and_modulus(p)
        if p.eta <= 0:
            raise ParameterError("eta", p.eta, "must be > 0")
        if p.calibration == "none":
            cal = {"k1": 0.0, "k2": 0.0, "m1": 0.0}
        elif p.calibration == "default":
            cal = load_calibration()
        else:
            try:
                cal = load_calibration(p.calibration)
            except (OSError, KeyError, ValueError) as exc:
                raise ParameterError("calibration", p.calibration, f"cannot read: {exc}") from exc
        self.k1 = cal["k1"] if math.isnan(p.k1) else p.k1
        self.k2 = cal["k2"] if math.isnan(p.k2) else p.k2
        self.m1 = cal["m1"] if math.isnan(p.m1) else p.m1
        grid = np.linspace(0.0, 3.0, 61)
        sig = [elastic_stress(x, 1.0, self.k1, self.k2) for x in grid]
        if np.any(np.diff(sig) <= 0) or 1.0 + 9.0 * self.m1 <= 0:
            raise ParameterError("k1", self.k1, "calibration must keep Sigma(s) increasing and "
                                 "m(s) > 0 up to s = 3 (D = 0.995)")
        if p.geometry not in ("disk", "sphere"):
            raise ParameterError("geometry", p.geometry, "must be 'disk' or 'sphere'")
        if p.channel_width and self.R >= 0.5 * p.channel_width:
            raise ParameterError("channel_width", p.channel_width, "cell larger than the channel")
        self.slope = (SLOPE_2D if p.geometry == "disk" else SLOPE_3D) * finite_size_factor(
            self.R / p.channel_width if p.channel_width else 0.0)
        self.tau = p.eta / self.G
        self.h = np.array([math.atanh(p.D0), 0.0])
        self.s_rest = math.atanh(p.D_rest)
        self.lam = 2.0 * p.D_rest / (1.0 + p.D_rest ** 2)
        self.phi_rest = float(p.angle_rest)
        self._form = None

    # ---- state vector of the continuous form (h, phi_rest) ----------------------------
    @property
    def x(self) -> np.ndarray:
        return np.array([self.h[0], self.h[1], self.phi_rest])

    @x.setter
    def x(self, value) -> None:
        self.h = np.array([float(value[0]), float(value[1])])
        self.phi_rest = float(value[2])

    def state_nominal(self) -> np.ndarray:
        """h on the scale of 2 Ca at e = 1 1/s (D ~ 1e-5 .. 1e-2 in water), the angle on 1 rad."""
        return np.array([max(2e-6, self.tau * self.slope)] * 2 + [1.0])

    def casadi_form(self):
        """f(t, x, u) -> (dx/dt, y), the continuous form (module docstring) as CasADi SX."""
        import casadi as ca
        t, x, u = ca.SX.sym("t"), ca.SX.sym("x", 3), ca.SX.sym("u", 2)
        p = self.p
        e, omega = u[0], u[1]
        h0, h1, phi = x[0], x[1], x[2]
        s = ca.sqrt(h0 * h0 + h1 * h1 + 1e-60)    # + 1e-60: a finite Jacobian at h = 0
        ss = ca.fmax(s, 1e-8)                      # Sigma(s)/s is smooth; its s -> 0 limit below
        sc2 = ca.fmin(s, S_CLAMP) ** 2
        over_s = self.G * ca.sinh(2.0 * ss) / (2.0 * ss) * (1.0 + self.k1 * sc2) / (1.0 + self.k2 * sc2)
        if p.Gamma:
            root = ca.sqrt(6.0 * ca.cosh(2.0 * ss) + 10.0)
            over_s += p.Gamma * math.pi * (6.0 * ca.sinh(ss) - 6.0 * ca.sinh(2.0 * ss) / root) / ss \
                / (4.0 * math.pi * self.R)
        alpha0 = (self.G + 0.75 * p.Gamma / self.R) / p.eta
        m = 1.0 + self.m1 * s * s
        alpha = ca.if_else(s < 1e-8, alpha0, over_s / p.eta) / m
        beta = self.slope / m
        dphi = 0.5 * omega - self.lam * e * ca.sin(2.0 * phi) if self.lam else 0.0 * phi
        dx = ca.vertcat(beta * e - alpha * h0 - omega * h1, -alpha * h1 + omega * h0, dphi)
        g0 = h0 + self.s_rest * ca.cos(2.0 * phi)
        g1 = h1 + self.s_rest * ca.sin(2.0 * phi)
        st = ca.sqrt(g0 * g0 + g1 * g1)
        angle = ca.if_else(st > 0, 0.5 * ca.atan2(g1, g0), 0.0)
        a, b = self.R * ca.exp(st), self.R * ca.exp(-st)
        c2, s2 = ca.cos(angle) ** 2, ca.sin(angle) ** 2
        X, Y = ca.sqrt(a * a * c2 + b * b * s2), ca.sqrt(a * a * s2 + b * b * c2)
        y = ca.vertcat(ca.tanh(st), angle, a, b, (X - Y) / (X + Y))
        return ca.Function(f"{self.name}_equations", [t, x, u], [dx, y], ["t", "x", "u"], ["dx", "y"])

    def _numeric_form(self):
        if self._form is None:
            self._form = self.casadi_form()
        return self._form

    def derivatives(self, t, x, u):
        return np.asarray(self._numeric_form()(t, x, u)[0], float).ravel()

    def outputs(self, t, x, u):
        return np.asarray(self._numeric_form()(t, x, u)[1], float).ravel()

    # ---- model pieces --------------------------------------------------------------
    def sigma(self, s: float) -> float:
        return elastic_stress(s, self.G, self.k1, self.k2, self.p.Gamma, self.R)

    def _coeffs(self, s: float):
        m = 1.0 + self.m1 * s * s
        if s < 1e-8:
            alpha = (self.G + 0.75 * self.p.Gamma / self.R) / self.p.eta
        else:
            alpha = self.sigma(s) / (self.p.eta * s)
        return alpha / m, self.slope / m

    def _advance(self, h0, e, omega, dt, sigma):
        """Exact solution of the frozen ODE over dt (coefficients at deformation sigma)."""
        alpha, beta = self._coeffs(sigma)
        # steady state of dh/dt = beta (e, 0) - alpha h + omega J h:  (alpha - omega J) h = beta e_hat
        den = alpha * alpha + omega * omega
        hs0 = beta * e * alpha / den
        hs1 = beta * e * omega / den
        d0, d1 = h0[0] - hs0, h0[1] - hs1
        decay = math.exp(-alpha * dt)
        c, sn = math.cos(omega * dt), math.sin(omega * dt)
        return hs0 + decay * (c * d0 - sn * d1), hs1 + decay * (sn * d0 + c * d1)

    def _do_step(self, t, dt):
        if dt <= 0.0:
            return None
        u = self.u + 0.5 * dt * self.du
        e, omega = float(u[0]), float(u[1])
        if self.lam:
            self.phi_rest = self._turn(self.phi_rest, e, dt) + 0.5 * omega * dt
        h0 = (float(self.h[0]), float(self.h[1]))

        def g(sig):
            x, y = self._advance(h0, e, omega, dt, sig)
            return math.hypot(x, y) - sig

        lo, glo = 0.0, g(0.0)
        if glo <= 0.0:
            self.h = np.array(self._advance(h0, e, omega, dt, 0.0))
            return None
        hi = max(math.hypot(*h0), 1e-3) * 2.0
        ghi = g(hi)
        while ghi > 0.0:
            lo, glo = hi, ghi
            hi *= 2.0
            if hi > 50.0:
                return 2  # Status.DISCARD: no deformation below s = 50 (D = 1 - 1e-43)
            ghi = g(hi)
        side = 0
        for _ in range(100):  # Illinois regula falsi
            mid = (lo * ghi - hi * glo) / (ghi - glo)
            gm = g(mid)
            if abs(gm) < 1e-13 * (1.0 + mid) or hi - lo < 1e-14:
                break
            if gm > 0.0:
                lo, glo = mid, gm
                if side == 1:
                    ghi *= 0.5
                side = 1
            else:
                hi, ghi = mid, gm
                if side == -1:
                    glo *= 0.5
                side = -1
        self.h = np.array(self._advance(h0, e, omega, dt, mid))
        return None

    def _turn(self, phi: float, e: float, dt: float) -> float:
        """Jeffery rotation of the resting ellipse by a held strain e: tan phi decays as
        exp(-2 lambda e dt) (exact), on the branch of phi."""
        k = math.floor(phi / math.pi + 0.5)
        p = phi - k * math.pi                       # in [-pi/2, pi/2)
        if abs(abs(p) - math.pi / 2) < 1e-15:
            return phi                              # across the flow: unstable equilibrium
        return k * math.pi + math.atan(math.tan(p) * math.exp(-2.0 * self.lam * e * dt))

    def _update_outputs(self):
        """The exact step's outputs (the continuous form's ``outputs`` give the same)."""
        h0, h1 = float(self.h[0]), float(self.h[1])
        if self.s_rest:
            h0 += self.s_rest * math.cos(2 * self.phi_rest)
            h1 += self.s_rest * math.sin(2 * self.phi_rest)
        s = math.hypot(h0, h1)
        angle = 0.5 * math.atan2(h1, h0) if s > 0 else 0.0
        a, b = self.R * math.exp(s), self.R * math.exp(-s)
        self.y[:] = (math.tanh(s), angle, a, b, axis_deformation(a, b, angle))

    def get_state(self):
        return (self.t, self.h.copy(), self.phi_rest, self.u.copy(), self.du.copy(), self.y.copy())

    def set_state(self, state):
        self.t, h, self.phi_rest, u, du, y = state
        self.h, self.u, self.du, self.y = h.copy(), u.copy(), du.copy(), y.copy()

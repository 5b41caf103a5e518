"""Silicone tubing between a syringe pump and the chip (thesis 4.5, appendix G).

Physics
-------
* Resistance: Hagen-Poiseuille, R = 8 mu L / (pi r^4) (thesis eq. 4.9 / G.4), for the REAL
  tube: 1 mm inner diameter, so r = 0.5 mm (4.5: "inner diameter of 1 mm and an outside
  diameter of 4 mm").  Appendix G writes "r: channel radius 2 mm" (the outer radius) and
  prints R_tube = 2.55e8 Pa s/m^3 for L = 100 mm -- which is in fact 8 mu L/(pi r^4) with
  r = 1 mm (the inner *diameter* used as radius); r = 2 mm would give 1.59e7.  The real
  bore gives 4.07e9 Pa s/m^3, 16x the printed value: at 30 uL/min the 100 mm tube drops
  2.0 Pa, comparable to the valve (2.5 Pa) and the chip, not negligible as appendix G
  concluded.
* Wall compliance: thick-walled linear elastic tube (Lame), inner/outer radius a/b,
  silicone E ~ 1-3 MPa (default 1.5 MPa), nu ~ 0.49, see components.fluidics.hydraulics.
* Optional trapped air bubble at the pump end: isothermal compliance V / p_abs.

Lumped model: ``n_segments`` T-sections (R/N, C/N each), flow in at the upstream end,
pressure imposed at the downstream end::

    q_in -> R/2N -> [p_1] -R/N- [p_2] ... [p_N] -> R/2N -> p_out
                      C/N (+air)  C/N       C/N

    C_k dp_k/dt = (flow in) - (flow out),  p_in = p_1 + q_in R/2N,  q_out = (p_N - p_out)/(R/2N)

With one segment and p_out held, the pressure relaxes with tau = C R / 2.  The system is
linear and integrated exactly (modal matrix exponential, components.fluidics.hydraulics.RCStepper); ``volume_in``/``volume_out``
are integrator states so volume_in = volume_out + volume_stored to round-off.

Co-simulation causality: input q_in (from a pump) and p_out (from the chip), outputs p_in
(feedthrough from q_in) and q_out (feedthrough from p_out).  Use ChipNetwork with
``include_tubing: false`` and a positive ``inlet_compliance`` downstream, so the chip's
``p_inlet`` has no feedthrough and the loop Tubing.q_out -> chip -> chip.p_inlet ->
Tubing.p_out is not algebraic.

``PiTubing`` is the tube the main job's assembly uses (components.device:STRETCHER): Pi sections
(half a segment's wall compliance at each end node), both ends flow-fed, every output a state::

    q_in -> [p_0] -R/N- [p_1] ... -R/N- [p_N] -> q_out
          C/2N + C_s + C_air + C_in  C/N    C/2N

    C_k dp_k/dt = (flow in) - (flow out),   d volume_in/dt = q_in,   d volume_out/dt = q_out

With one segment it is exactly the tube of ChipNetwork's lumped network (``include_tubing``:
the pump node with C/2 + syringe + air, R_tube, the inlet node with C/2).  Its downstream
pressure p_out (a state: no feedthrough) is the chip's pressure boundary
(components.fluidics.chip:PressureFedChip), and the chip returns the flow it draws (feedthrough
from that pressure), so the split network has the lumped one's nodes, resistances and
compliances: the same ODE, no algebraic loop, no extra compliance.  C_in is the input
``compliance`` (NaN = 0), e.g. components.fluidics.bubble:TubingBubble's C(p) of trapped air.
With p_N held at 0 (a chip of no resistance) the pump node relaxes with tau = (C/2N) R/N,
i.e. C R / 2 for one segment.  Volume: volume_in = volume_out + volume_stored to round-off
for a held compliance.
"""
from __future__ import annotations

import math

import numpy as np

from cosim.component import ContinuousComponent, ParameterError, Status
from cosim.variables import input, output, parameter

from components.fluidics import hydraulics as hy


def tube_resistance(inner_diameter: float, length: float, mu: float = hy.WATER_VISCOSITY) -> float:
    """Poiseuille resistance of a tube from its inner DIAMETER (r = d/2)."""
    return hy.poiseuille_tube_resistance(mu, length, inner_diameter / 2.0)


def tube_compliance(inner_diameter: float, outer_diameter: float, length: float,
                    youngs_modulus: float = 1.5e6, poisson: float = 0.49, ends: str = "plane_strain") -> float:
    """Lame wall compliance of a tube from its diameters."""
    return hy.thick_tube_compliance(inner_diameter / 2.0, outer_diameter / 2.0, length,
                                    youngs_modulus, poisson, ends)


# the tube's wall, bore and liquid: the parameters both tube models share
TUBE_WALL = (
    parameter("inner_diameter", "m", 1e-3, "tube bore (thesis 4.5: 1 mm)", min=0.0, max=0.02),
    parameter("outer_diameter", "m", 4e-3, "tube outside diameter (4.5: 4 mm)", min=0.0, max=0.05),
    parameter("length", "m", 0.1, "tube length (app. G estimate: 100 mm)", min=0.0, max=10.0),
    parameter("youngs_modulus", "Pa", 1.5e6, "silicone rubber, 1-3 MPa", min=1.0, max=1e12),
    parameter("poisson", "1", 0.49, "Poisson ratio", min=0.0, max=0.4999),
    parameter("ends", "", "plane_strain", "plane_strain|plane_stress", type="string"),
    parameter("viscosity", "Pa*s", hy.WATER_VISCOSITY, "liquid viscosity", min=1e-4, max=10.0),
)


def _wall_compliance_and_resistance(p) -> tuple[float, float]:
    """The tube's wall compliance (Lame) and Hagen-Poiseuille resistance from its parameters,
    each checked (one-line ParameterError naming the key)."""
    if int(p.n_segments) < 1:
        raise ParameterError("n_segments", p.n_segments, "need at least one segment")
    if not 0 < p.inner_diameter < p.outer_diameter:
        raise ParameterError("inner_diameter", p.inner_diameter, "need 0 < inner < outer diameter")
    if p.length <= 0:
        raise ParameterError("length", p.length, "length must be positive")
    try:
        C_wall = tube_compliance(p.inner_diameter, p.outer_diameter, p.length, p.youngs_modulus, p.poisson, p.ends)
    except ValueError as exc:
        raise ParameterError("ends", p.ends, str(exc)) from None
    return C_wall, tube_resistance(p.inner_diameter, p.length, p.viscosity)


class Tubing(ContinuousComponent):
    """Elastic silicone tube with optional air bubble: R-C ladder, exact stepping."""

    variables = (
        *TUBE_WALL,
        parameter("air_volume", "m^3", 0.0, "trapped air at the upstream end", min=0.0, max=1e-4),
        parameter("p_atm", "Pa", hy.P_ATM, "atmospheric pressure", min=1.0, max=1e6),
        parameter("extra_compliance", "m^3/Pa", 0.0, "e.g. syringe compliance, at the upstream node", min=0.0, max=1e-9),
        parameter("n_segments", "1", 1, "number of T-sections", type="integer", min=1, max=1000),
        input("q_in", "m^3/s", 0.0, "flow pushed into the upstream end"),
        input("p_out", "Pa", 0.0, "gauge pressure at the downstream end"),
        output("p_in", "Pa", 0.0, "gauge pressure at the upstream end", depends_on=("q_in",)),
        output("q_out", "m^3/s", 0.0, "flow leaving the downstream end", depends_on=("p_out",)),
        output("volume_stored", "m^3", 0.0, "sum C p"),
        output("volume_in", "m^3", 0.0, "integral of q_in"),
        output("volume_out", "m^3", 0.0, "integral of q_out"),
    )

    def setup(self):
        p = self.p
        N = int(p.n_segments)
        self.C_wall, self.R = _wall_compliance_and_resistance(p)
        C = np.full(N, self.C_wall / N)
        C[0] += hy.air_compliance(p.air_volume, p.p_atm) + p.extra_compliance
        self.C = C
        Rs, Rh = self.R / N, self.R / (2 * N)
        self.Rh = Rh
        G = np.zeros((N, N))
        for k in range(N - 1):
            g = 1.0 / Rs
            G[k, k] += g; G[k + 1, k + 1] += g; G[k, k + 1] -= g; G[k + 1, k] -= g  # noqa: E702
        G[N - 1, N - 1] += 1.0 / Rh
        K = np.zeros((N, 2))
        K[0, 0] = 1.0          # q_in
        K[N - 1, 1] = 1.0 / Rh  # p_out through R/2N
        Hp = np.zeros((2, N))
        Hu = np.array([[1.0, 0.0], [0.0, -1.0 / Rh]])
        Hp[1, N - 1] = 1.0 / Rh
        self.stepper = hy.RCStepper(C, G, K, Hp, Hu)
        n = N + 2
        A = np.zeros((n, n))
        B = np.zeros((n, 2))
        A[:N, :N] = -G / C[:, None]
        B[:N] = K / C[:, None]
        A[N:, :N], B[N:] = Hp, Hu
        self.N = N
        self.states = tuple(f"p_{k}" for k in range(N)) + ("volume_in", "volume_out")
        self.A, self.B = A, B
        self.x = np.zeros(n)

    def time_constants(self) -> np.ndarray:
        return self.stepper.time_constants()

    def derivatives(self, t, x, u):
        return self.A @ x + self.B @ u

    def outputs(self, t, x, u):
        N = self.N
        return np.array([x[0] + u[0] * self.Rh, (x[N - 1] - u[1]) / self.Rh,
                         float(self.C @ x[:N]), x[N], x[N + 1]])

    def _do_step(self, t, dt):
        if dt <= 0:
            return Status.OK
        N = self.N
        p1, vol = self.stepper.step(self.x[:N], self.u, self.du, dt)
        self.x = np.concatenate([p1, self.x[N:] + vol])
        return Status.OK


def extra(c):
    """An extra compliance input: NaN or negative = 0 (not connected)."""
    c = float(c)
    return c if math.isfinite(c) and c > 0 else 0.0


class PiTubing(ContinuousComponent):
    """Elastic tube (syringe compliance and trapped air at the pump end) as a Pi ladder, both
    ends flow-fed, pressures as states (module doc): the main job's tubing."""

    variables = (
        *TUBE_WALL,
        parameter("syringe_compliance", "m^3/Pa", 8e-14, "syringe barrel (and plunger) at the pump end "
                  "(10 mL plastic, thin-wall estimate; see ChipNetwork)", min=0.0, max=1e-9),
        parameter("air_volume", "m^3", 0.0, "trapped air at the pump end (isothermal V / p_atm)", min=0.0, max=1e-4),
        parameter("p_atm", "Pa", hy.P_ATM, "atmospheric pressure", min=1.0, max=1e6),
        parameter("n_segments", "1", 1, "number of Pi sections", type="integer", min=1, max=1000),
        input("q_in", "m^3/s", 0.0, "flow the pump pushes into the upstream end"),
        input("q_out", "m^3/s", 0.0, "flow drawn from the downstream end (the chip's inflow)"),
        input("compliance", "m^3/Pa", 0.0, "extra compliance at the pump end, e.g. a trapped bubble's C(p) (NaN = 0)"),
        output("p_in", "Pa", 0.0, "gauge pressure at the pump end", depends_on=(), nominal=10.0),
        output("p_out", "Pa", 0.0, "gauge pressure at the downstream end (the chip inlet)", depends_on=(), nominal=10.0),
        output("volume_stored", "m^3", 0.0, "sum C p", depends_on=("compliance",), nominal=1e-13),
        output("volume_in", "m^3", 0.0, "integral of q_in", depends_on=(), nominal=1e-13),
        output("volume_out", "m^3", 0.0, "integral of q_out", depends_on=(), nominal=1e-13),
    )

    def setup(self):
        p = self.p
        N = int(p.n_segments)
        self.C_wall, self.R = _wall_compliance_and_resistance(p)
        C = np.full(N + 1, self.C_wall / N)
        C[0] = C[N] = self.C_wall / (2 * N)
        C[0] += hy.air_compliance(p.air_volume, p.p_atm) + p.syringe_compliance
        self.C = C
        g = N / self.R
        G = np.zeros((N + 1, N + 1))
        for k in range(N):
            G[k, k] += g; G[k + 1, k + 1] += g; G[k, k + 1] -= g; G[k + 1, k] -= g  # noqa: E702
        self.G = G
        K = np.zeros((N + 1, 3))
        K[0, 0], K[N, 1] = 1.0, -1.0           # the compliance input does not drive the pressures
        self.K = K
        self.N = N
        self.states = tuple(f"p_{k}" for k in range(N + 1)) + ("volume_in", "volume_out")
        self._steppers: dict = {}
        self.x = np.zeros(N + 3)

    def node_compliances(self, u) -> np.ndarray:
        return self._with_extra(extra(u[2]))

    def _with_extra(self, c_extra: float) -> np.ndarray:
        C = self.C.copy()
        C[0] += c_extra
        return C

    def stepper(self, c_extra: float = 0.0) -> hy.RCStepper:
        """The exact modal stepper for a held extra compliance (cached per value)."""
        s = self._steppers.get(c_extra)
        if s is None:
            Hu = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
            s = hy.RCStepper(self._with_extra(c_extra), self.G, self.K, np.zeros((2, self.N + 1)), Hu)
            if len(self._steppers) > 16:
                self._steppers.clear()
            self._steppers[c_extra] = s
        return s

    def time_constants(self) -> np.ndarray:
        return self.stepper().time_constants()

    def state_nominal(self) -> np.ndarray:
        """Pressures on a 1 Pa scale, volumes on 1 s of 1 uL/min (1.7e-11 m^3)."""
        return np.r_[np.ones(self.N + 1), np.full(2, 1.7e-11)]

    def derivatives(self, t, x, u):
        N = self.N
        q = np.nan_to_num(np.asarray(u[:2], float))
        dp = (self.K[:, :2] @ q - self.G @ x[:N + 1]) / self.node_compliances(u)
        return np.r_[dp, q]

    def outputs(self, t, x, u):
        N = self.N
        return np.array([x[0], x[N], float(self.node_compliances(u) @ x[:N + 1]), x[N + 1], x[N + 2]])

    def casadi_form(self):
        import casadi as ca
        N = self.N
        t, x, u = ca.SX.sym("t"), ca.SX.sym("x", N + 3), ca.SX.sym("u", 3)
        q = ca.vertcat(*[ca.if_else(ca.fabs(u[i]) < ca.inf, u[i], 0.0) for i in (0, 1)])
        c = u[2]
        C = ca.SX(self.C)
        C[0] += ca.if_else(ca.logic_and(ca.fabs(c) < ca.inf, c > 0), c, 0.0)
        p = x[:N + 1]
        dx = ca.vertcat((ca.SX(self.K[:, :2]) @ q - ca.SX(self.G) @ p) / C, q)
        y = ca.vertcat(x[0], x[N], ca.dot(C, p), x[N + 1], x[N + 2])
        return ca.Function(f"{self.name}_equations", [t, x, u], [dx, y], ["t", "x", "u"], ["dx", "y"])

    def _do_step(self, t, dt):
        if dt <= 0:
            return Status.OK
        N = self.N
        u0 = np.nan_to_num(np.asarray(self.u, float))
        du = np.nan_to_num(np.asarray(self.du, float))
        u0[2] = du[2] = 0.0
        p1, vol = self.stepper(extra(self.u[2])).step(self.x[:N + 1], u0, du, dt)
        x_new = np.concatenate([p1, self.x[N + 1:] + vol])
        if not np.all(np.isfinite(x_new)):
            return Status.DISCARD
        self.x = x_new
        return Status.OK

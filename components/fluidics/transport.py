r"""Transport of a cell's centroid: T-junction -> top arm -> stagnation point -> outlet.

Physics (Stokes flow, Re -> 0; thesis sections 4.2, 5.2; DESIGN.md section 4 "Chip")
------------------------------------------------------------------------------------
The cell (radius ~5 um, section 3.6) is small against the arm (a/W <= 0.1), so its centroid
follows the undisturbed liquid velocity at its position (Faxen corrections ~ (a/W)^2 are
neglected).  Four phases:

0. *waiting* at the T-junction, a distance ``junction_distance`` (3 mm, section 4.2) up the
   top arm, until the ``release`` input rises through 0.5.
1. *arm transit*: straight down the top arm at fixed lateral offset x and depth z,

       dy/dt = -V g(y/W),   V = U * f(x, z),   U = q_arm_top / (W H),

   f(x, z) = u(x, z)/U_mean the rectangular-duct series (Bruus 2008 eq. 4.47; f = 2.096 on
   the axis of a square duct) and g the 2D Stokes centreline profile of the cross slot
   normalised to 1 in the developed arm (components.fluidics.crossslot_flow, ``centreline``; g = 1
   if ``entrance_profile`` is false).  The time to go from y0 to y is
   tau(y)/V with tau(y) = int_y^y0 dy'/g(y'/W), tabulated once, so the step is exact for
   any dt with held inputs.  The time of flight is the time from release until y reaches
   ``arrival_distance`` (default W: the edge of the cross, where the camera sees it); the
   ``time_of_flight`` output is -1 (a finite "not yet known" sentinel) until then.
2. *saddle*: near the centre the flow is planar extension about the (moving) stagnation
   point (xs, ys) with strain rate e (inputs, from components.fluidics.chip:ChipNetwork):

       dx/dt = e (x - xs),   dy/dt = -e (y - ys)

   solved exactly over each step:  x <- xs + (x - xs) exp(e dt),
   y <- ys + (y - ys) exp(-e dt).  An offset along the outlet axis grows like exp(e t): the
   saddle instability the controller has to beat.  With linearly extrapolated inputs
   (``du``: e = e0 + e' s, xs = xs0 + xs' s) the offset d = x - xs obeys
   d' = e(s) d - xs', solved in closed form with the integral by Gauss-Legendre on
   substeps of e*h <= ``max_substep_strain`` (exact to round-off, any dt).  Phase 1 hands
   over to phase 2 where the saddle speed e (y - ys) first drops below the arm speed
   V g(y/W), searched within 2 W of ys (forced at 0.25 W), which keeps the velocity
   continuous when e and V are consistent.
3. *outlet transit*: once |x - xs| > W the cell runs down the outlet arm on the side it
   left by, dx/dt = +-V g(|x|/W), y held (by the 4-fold symmetry and reversibility of
   Stokes flow the outlet centreline profile equals the inlet one).  The outlet speed uses
   q_arm_top (a balanced split; the outlet flows are not inputs here).
4. *gone*: past ``outlet_length``; position frozen.

Depth z: a state.  At zero Re a cell has no cross-stream drift in Poiseuille flow (Stokes
reversibility; inertial Segre-Silberberg lift ~ Re (a/W)^2 is neglected); it sediments:

    dz/dt = -v_s,   v_s = 2 a^2 (rho_cell - rho_fluid) g / (9 eta)   (Stokes, sphere),

clamped to |z| <= H/2 - a (the cell rests on the floor; the wall's hydrodynamic hindrance
near contact is neglected).  On by default: a fibroblast (a = 5 um, rho_cell ~ 1060 kg/m^3,
drho ~ 50-70 kg/m^3 in water) settles 3.3 um/s, i.e. it leaves the 2.5 um depth of field of
section 4.6 in under a second and reaches the floor of a 100 um channel in ~14 s (of a
deeper chip later); a viscous buffer slows it by eta / 1 mPa s, a density-matched one stops
it.  ``settling_velocity`` overrides the Stokes value (0 = neutrally buoyant).  The camera
renders the defocus z - z_focus (components/camera: D shrinks by ~13-25 % at 5 um).
z enters the arm speed through f(x, z): a cell off the mid-plane is slower
(section 5.1.6: "the fastest moving fibroblasts are in the middle of the channel").

Continuous form (hybrid master)
-------------------------------
The same phases as an ODE in the state X = (x, y, z) with the phase a discrete state
(``discrete_state``: phase, time of flight, resting on a wall), the right-hand sides above
(arm: dy/dt = -V g(y/W) with the FEM profile g as the same PCHIP; saddle: dx/dt = k e (x - xs),
dy/dt = -k e (y - ys), k = e(z)/e(0); outlet: dx/dt = +-V g(|x|/W); dz/dt = -v_s off the
walls) and the phase changes as state events (``casadi_indicators``, compiled into the hybrid
master's C step loop; ``event_indicators`` evaluates the same expression): y down to the hand-over
point (the search's linear interpolant at the cell's own position, on the current inputs: the
same zero, ``_sx_handover``), y through ``arrival_distance`` (the time of flight), |x - xs| up to
W, |x| up to ``outlet_length``, z onto the wall it settles towards.  The release is an
input event (``time_event`` at the instant the ``release`` input rises through 0.5).  One
CasADi expression gives ``derivatives``, ``outputs`` and ``casadi_form``, so the hybrid master
co-integrates the cell's path with the chip by its error-controlled solver instead of feeding
this component's exact step inputs interpolated over a communication step.  The arm phase's
back-flow clamp (the cell held at the junction) is not in the continuous form.

Sources: thesis 4.2 (T-junction 3 mm, 30 uL/min -> 1 mm/s in the 500 um arms), 5.1.6, 5.2;
Bruus, Theoretical Microfluidics (2008) ch. 4; components/fluidics/crossslot_flow.py.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import PchipInterpolator

from cosim.component import ContinuousComponent, ParameterError, Status
from cosim.variables import input, output, parameter

from components.fluidics.crossslot_flow import duct_velocity_ratio, load_coefficients

WAITING, TRANSIT, SADDLE, OUTLET, GONE = 0, 1, 2, 3, 4

_IN = ("strain_rate", "x_stagnation", "y_stagnation", "q_arm_top", "release")
_VEL_DEPS = ("strain_rate", "x_stagnation", "y_stagnation", "q_arm_top")


G_EARTH = 9.81


def duct_ratio_sx(s, z, width, depth, nterms: int):
    """``duct_velocity_ratio`` (components.fluidics.crossslot_flow, Bruus 2008 eq. 4.47) as a
    CasADi expression of the lateral position s and depth z: for odd n = 1 .. 2 nterms - 1,

        u / U = 4 h^2 / (pi^3 U_q) sum_n n^-3 (1 - cosh(n pi s / h) / cosh(n pi w / 2h)) sin(n pi (z + h/2) / h)

    with the cosh ratio written stably, exp(a - b) (1 + exp(-2 a)) / (1 + exp(-2 b)), a = n pi |s| / h,
    b = n pi w / 2h.  The same sum, written with three transcendental calls instead of 3 nterms:
    exp(a - b) = E^n and exp(-2 a) = F^n with E = exp(pi (|s| - w/2) / h) <= 1 and F = exp(-2 pi |s| / h)
    <= 1 (odd powers by E^(n+2) = E^n E^2: relative error <= n eps, no overflow since E, F <= 1),
    and sin(n theta) by the rotation sin((n+2) theta) = sin(n theta) cos(2 theta) + cos(n theta)
    sin(2 theta) (with the cosine's twin; error ~ n eps)."""
    import casadi as ca
    h, w = depth, width
    n = np.arange(1, 2 * nterms, 2, dtype=float)
    q = h ** 3 * w / 12.0 * (1.0 - np.sum(192.0 * h / (np.pi ** 5 * n ** 5 * w) * np.tanh(n * np.pi * w / (2 * h))))
    denominator = 1 + np.exp(-2 * (n * np.pi * w / (2 * h)))
    abs_s = ca.fabs(s)
    E, F = ca.exp(np.pi / h * abs_s - np.pi * w / (2 * h)), ca.exp(-2.0 * np.pi / h * abs_s)
    E2, F2 = E * E, F * F
    theta = np.pi / h * (z + h / 2.0)
    sin_n, cos_n, sin2, cos2 = ca.sin(theta), ca.cos(theta), ca.sin(2.0 * theta), ca.cos(2.0 * theta)
    En, Fn, total = E, F, 0.0
    for k, nk in enumerate(n):
        if k:
            En, Fn = En * E2, Fn * F2
            sin_n, cos_n = sin_n * cos2 + cos_n * sin2, cos_n * cos2 - sin_n * sin2
        ratio = En * (1 + Fn) / float(denominator[k])
        total = total + float(1.0 / nk ** 3) * (1.0 - ratio) * sin_n
    return total * float(4 * h ** 2 / np.pi ** 3 / (q / (w * h)))


def stokes_settling_velocity(radius: float, delta_rho: float, eta: float) -> float:
    """Stokes sedimentation speed of a sphere, 2 a^2 drho g / (9 eta) (m/s, > 0 downwards)."""
    return 2.0 * radius ** 2 * delta_rho * G_EARTH / (9.0 * eta)


class CellTransport(ContinuousComponent):
    """Centroid of one cell from the T-junction through the cross slot (module docstring)."""

    states = ("x", "y", "z")
    not_state = ("_form", "_indicators")

    variables = (
        parameter("width", "m", 500e-6, "cross-slot arm width W (4.2)", min=1e-9, max=5e-3),
        parameter("depth", "m", 0.0, "channel depth H (0 = equal to width, 4.2)", min=0.0, max=5e-3),
        parameter("junction_distance", "m", 3.0e-3, "T-junction to centre along the top arm (4.2)", min=0.0, max=0.1),
        parameter("outlet_length", "m", 6.0e-3, "centre to outlet hole; beyond it the cell is gone", min=0.0, max=0.1),
        parameter("x0", "m", 0.0, "lateral offset of the cell in the top arm at release", min=-5e-3, max=5e-3),
        parameter("z0", "m", 0.0, "depth position at release, from the mid-plane", min=-5e-3, max=5e-3),
        parameter("cell_radius", "m", 5e-6, "cell radius (10 um fibroblast, 3.6)", min=0.0, max=1e-4),
        parameter("settling_velocity", "m/s", math.nan, "sedimentation speed along -z (nan = Stokes "
                  "from the densities, 0 = neutrally buoyant)", min=-0.01, max=0.01),
        parameter("cell_density", "kg/m^3", 1060.0, "cell density (fibroblast ~1050-1070, assumed)", min=0.0, max=3000.0),
        parameter("fluid_density", "kg/m^3", 1000.0, "suspending fluid density (water)", min=0.0, max=3000.0),
        parameter("eta", "Pa*s", 1.0e-3, "suspending fluid viscosity (for the settling speed)", min=1e-9, max=10.0),
        parameter("arrival_distance", "m", 0.0, "time of flight ends at y = this (0 = W)", min=0.0, max=0.1),
        parameter("entrance_profile", "", True, "use the FEM centreline profile g(y) (else g = 1)", type="boolean"),
        parameter("coefficient_case", "", "", "entry of crossslot_coefficients.json ('' = built chip)", type="string"),
        parameter("max_substep_strain", "1", 1.0, "substep limit e*dt when inputs are extrapolated", min=1e-6, max=100.0),
        input("strain_rate", "1/s", 0.0, "centre extension rate e"),
        input("x_stagnation", "m", 0.0, "stagnation point x"),
        input("y_stagnation", "m", 0.0, "stagnation point y"),
        input("q_arm_top", "m^3/s", 0.0, "flow down the top arm"),
        input("release", "1", 0.0, "rising edge through 0.5 releases a cell at the T-junction"),
        output("x", "m", 0.0, "cell centroid x (outlet axis)"),
        output("y", "m", 0.0, "cell centroid y (inlet axis)"),
        output("z", "m", 0.0, "cell centroid depth from the mid-plane"),
        output("vx", "m/s", 0.0, "cell velocity x", depends_on=_VEL_DEPS),
        output("vy", "m/s", 0.0, "cell velocity y", depends_on=_VEL_DEPS),
        output("phase", "1", 0.0, "0 waiting, 1 arm, 2 centre (saddle), 3 outlet arm, 4 gone"),
        output("in_centre", "1", 0.0, "1 while in the saddle region"),
        output("time_of_flight", "s", -1.0,
               "release -> y = arrival_distance; -1 = not yet known (before arrival or release)"),
    )

    # ---- set-up ---------------------------------------------------------------------
    def setup(self):
        p = self.p
        self.W = p.width
        self.H = p.depth if p.depth > 0 else p.width
        if p.cell_radius >= 0.5 * min(self.W, self.H):
            raise ParameterError("cell_radius", p.cell_radius, "cell does not fit in the arm")
        if abs(p.x0) > 0.5 * self.W - p.cell_radius:
            raise ParameterError("x0", p.x0, "release offset outside the arm")
        if abs(p.z0) > 0.5 * self.H - p.cell_radius:
            raise ParameterError("z0", p.z0, "release depth outside the channel")
        if p.junction_distance <= 2.0 * self.W:
            raise ParameterError("junction_distance", p.junction_distance,
                                 "T-junction must be more than 2 W up the arm")
        self.y_arrive = p.arrival_distance if p.arrival_distance > 0 else self.W
        self.v_settle = stokes_settling_velocity(p.cell_radius, p.cell_density - p.fluid_density, p.eta) \
            if math.isnan(p.settling_velocity) else p.settling_velocity
        # centreline profile g(s), s = distance from the centre / W
        coef = load_coefficients(self.W, case=p.coefficient_case or None)
        prof = coef.get("strain_profile")
        self._ez = None if prof is None else (np.asarray(prof["z_over_H"]), np.asarray(prof["e_over_e_mid"]))
        if p.entrance_profile:
            c = coef["centreline"]
            s = np.asarray(c["s_over_W"])
            v = np.asarray(c["inlet_arm_minus_v_over_U"])
            g = v / v[-1]
            s_end = s[-1]
            self._g = PchipInterpolator(s, g, extrapolate=False)
        else:
            s_end = 0.0
            self._g = None
        # tau(y) = int_y^Y dy'/g(y'/W) on a grid from 0.2 W to max(junction, outlet)
        Y = max(p.junction_distance, p.outlet_length)
        lo = 0.2 * self.W
        mid = max(min(s_end * self.W, Y), lo)
        grid = np.unique(np.concatenate([np.linspace(lo, mid, 4001), np.linspace(mid, Y, 201)]))
        gi = self.g(grid)
        inv = 1.0 / gi
        seg = 0.5 * (inv[1:] + inv[:-1]) * np.diff(grid)
        tau = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])  # tau(Y) = 0
        self._grid, self._tau = grid, tau  # tau decreasing in y
        self._ymax = Y
        self.reset_cell()
        self._release_prev = 0.0
        self._form = self._indicators = None

    def g(self, y):
        """Centreline profile at distance y (m) from the centre, 1 in the developed arm."""
        y = np.abs(np.asarray(y, dtype=float))
        if self._g is None:
            return np.ones_like(y)
        s = y / self.W
        out = np.ones_like(s)
        inside = s <= self._g.x[-1]
        out[inside] = self._g(s[inside])
        return out

    def tau(self, y):
        return np.interp(y, self._grid, self._tau)

    def tau_inv(self, t):
        # tau is decreasing: interpolate on the reversed arrays
        return np.interp(t, self._tau[::-1], self._grid[::-1])

    def reset_cell(self):
        p = self.p
        self.phase = WAITING
        self.px, self.py, self.pz = p.x0, p.junction_distance, p.z0
        self.t_release = float("nan")
        self.tof = float("nan")
        self.resting = False

    def place(self, x, y, z=0.0, phase=SADDLE, t=None):
        """Put the cell somewhere (tests, scenarios starting mid-way)."""
        self.px, self.py, self.pz, self.phase = float(x), float(y), float(z), int(phase)
        self.t_release = self.t if t is None else t
        self._update_outputs()

    # ---- helpers ----------------------------------------------------------------------
    def arm_speed(self, q, lateral, z):
        U = q / (self.W * self.H)
        # the centre of a cell of radius a stays a from the walls (a cell leaving the saddle
        # near a corner enters the outlet arm at the wall, where the duct velocity is 0)
        a = self.p.cell_radius
        lat = np.clip(lateral, -0.5 * self.W + a, 0.5 * self.W - a)
        zz = np.clip(z, -0.5 * self.H + a, 0.5 * self.H - a)
        return U * float(duct_velocity_ratio(lat, zz, self.W, self.H, nterms=60))

    def strain_factor(self, z) -> float:
        """e(z)/e(0) at depth z from the mid-plane (3D coefficients; 1 for 2D ones)."""
        if self._ez is None:
            return 1.0
        return float(np.interp(abs(z) / self.H, *self._ez))

    def _zlim(self):
        return 0.5 * self.H - self.p.cell_radius

    def _switch_point(self, V, e, ys):
        """Largest y within (ys, ys + 2W] where the saddle speed <= the arm speed."""
        W = self.W
        y_force = ys + 0.25 * W
        if not (V > 0 and e > 0):
            return y_force
        yy = ys + np.linspace(0.25, 2.0, 176) * W
        ok = V * self.g(yy) - e * (yy - ys) >= 0.0
        if not ok.any():
            return y_force
        i = int(np.nonzero(ok)[0].max())
        if i == len(yy) - 1:
            return float(yy[-1])
        c0 = V * self.g(yy[i]) - e * (yy[i] - ys)
        c1 = V * self.g(yy[i + 1]) - e * (yy[i + 1] - ys)
        return float(yy[i] + (yy[i + 1] - yy[i]) * c0 / (c0 - c1))

    # ---- stepping ---------------------------------------------------------------------
    def _do_step(self, t, dt):
        rel = self.u[4]
        if rel >= 0.5 and self._release_prev < 0.5:
            self.reset_cell()
            self.phase = TRANSIT
            self.t_release = t
        self._release_prev = rel
        if dt <= 0.0:
            return Status.OK
        s, remaining = 0.0, dt
        for _ in range(100000):
            if remaining <= 0.0 or self.phase in (WAITING, GONE):
                break
            used = self._advance(t, s, remaining)
            s += used
            remaining = dt - s
            if used <= 0.0 and self.phase not in (WAITING, GONE):
                # phase changed without time passing; loop again
                continue
        # depth: settling, clamped at the walls
        if self.phase not in (WAITING, GONE) and self.v_settle != 0.0:
            zl = self._zlim()
            self.pz = float(np.clip(self.pz - self.v_settle * dt, -zl, zl))
        if not all(map(math.isfinite, (self.px, self.py, self.pz))):
            return Status.DISCARD
        return Status.OK

    def _inputs_mid(self, s, h):
        return self.input_at(s + 0.5 * h)

    def _advance(self, t, s, h):
        """Advance the current phase by at most h from step offset s; return time used."""
        if self.phase == TRANSIT:
            return self._transit(t, s, h)
        if self.phase == SADDLE:
            return self._saddle(s, h)
        if self.phase == OUTLET:
            return self._outlet(s, h)
        return h

    def _transit(self, t, s, h):
        e, xs, ys, q, _ = self._inputs_mid(s, h)
        zmid = self.pz - 0.5 * self.v_settle * h
        V = self.arm_speed(q, self.px, zmid)
        # not below the tau table (0.2 W): there tau is clamped and the rest of the path
        # would take no time (a stagnation point at ys < -0.05 W put the cell 8 um on in one step)
        y_sw = max(self._switch_point(V, e * self.strain_factor(zmid), ys), float(self._grid[0]))
        if self.py <= y_sw:
            self.phase = SADDLE
            return 0.0
        if V == 0.0:
            return h
        tau0 = float(self.tau(self.py))
        tau_sw = float(self.tau(y_sw))
        tau1 = tau0 + V * h
        used = h
        if tau1 >= tau_sw:
            used = (tau_sw - tau0) / V
            tau1 = tau_sw
        tau1 = max(tau1, 0.0)  # back-flow cannot push it past the junction
        # time of flight: crossing y_arrive in this sub-interval
        if math.isnan(self.tof) and self.y_arrive >= y_sw:
            ta = float(self.tau(self.y_arrive))
            if tau0 <= ta <= tau1 and V > 0:
                self.tof = t + s + (ta - tau0) / V - self.t_release
        self.py = float(self.tau_inv(tau1)) if tau1 < tau_sw else y_sw
        if used < h:
            self.phase = SADDLE
        return used

    _GL = np.polynomial.legendre.leggauss(12)

    def _saddle_offsets(self, dx0, dy0, e_a, de, sx, sy, tau):
        """Offsets from the stagnation point after time tau, exact for linear inputs.

        d' = e(s) d - xs'(s) with e = e_a + de s and xs' = sx constant has the solution
        d(tau) = Phi(tau) d0 - sx int_0^tau Phi(tau)/Phi(s) ds, Phi = exp(e_a s + de s^2/2)
        (and e -> -e, sx -> sy for y); the integral by 12-point Gauss-Legendre on a
        substep with |e| tau <= max_substep_strain is exact to round-off.
        """
        E = lambda q: e_a * q + 0.5 * de * q * q
        Et = E(tau)
        gx, gw = self._GL
        sig = 0.5 * tau * (gx + 1.0)
        w = 0.5 * tau * gw
        ix = np.sum(w * np.exp(np.clip(Et - E(sig), -700, 700))) if sx else 0.0
        iy = np.sum(w * np.exp(np.clip(-Et + E(sig), -700, 700))) if sy else 0.0
        return (dx0 * math.exp(min(Et, 700.0)) - sx * ix,
                dy0 * math.exp(max(-Et, -700.0)) - sy * iy)

    def _saddle(self, s, h):
        ramp = bool(np.any(self.du[:3]))
        k = self.strain_factor(self.pz)  # the chip's e is the mid-plane value
        e0 = k * self.input_at(s)[0]
        nsub = 1 if not ramp else max(1, math.ceil(abs(e0) * h / self.p.max_substep_strain),
                                      math.ceil(abs(e0 + k * self.du[0] * h) * h / self.p.max_substep_strain))
        nsub = min(nsub, 100000)
        hs = h / nsub
        used = 0.0
        W = self.W
        de, sx, sy = (k * self.du[0], self.du[1], self.du[2]) if ramp else (0.0, 0.0, 0.0)
        for _ in range(nsub):
            e, xs, ys, _, _ = self.input_at(s + used)
            e *= k
            dx, dy = self.px - xs, self.py - ys
            tstep, leave = hs, False
            ndx, ndy = self._saddle_offsets(dx, dy, e, de, sx, sy, hs)
            if abs(ndx) >= W:
                leave = True
                if not ramp and e > 0 and dx != 0.0:
                    tstep = max(math.log(W / abs(dx)) / e, 0.0)
                else:  # bisection on the closed form
                    lo, hi = 0.0, hs
                    for _ in range(60):
                        mid = 0.5 * (lo + hi)
                        if abs(self._saddle_offsets(dx, dy, e, de, sx, sy, mid)[0]) >= W:
                            hi = mid
                        else:
                            lo = mid
                    tstep = hi
                ndx, ndy = self._saddle_offsets(dx, dy, e, de, sx, sy, tstep)
            # time of flight, if y = arrival_distance is reached inside the saddle region
            ya = self.y_arrive - ys
            if math.isnan(self.tof) and ya > 0 and dy >= ya > ndy:
                ta = math.log(dy / ya) / e if e > 0 else tstep
                self.tof = self.t + s + used + min(ta, tstep) - self.t_release
            used += tstep
            xs1, ys1 = self.input_at(s + used)[1:3]
            self.px, self.py = xs1 + ndx, ys1 + ndy
            if leave:
                self.px = xs1 + math.copysign(W, ndx)
                self.phase = OUTLET
                return used
        return h

    def _outlet(self, s, h):
        _, _, _, q, _ = self._inputs_mid(s, h)
        V = self.arm_speed(q, self.py, self.pz)
        sgn = 1.0 if self.px >= 0 else -1.0
        r = abs(self.px)
        r = max(r, self._grid[0])
        tau1 = float(self.tau(r)) - V * h
        if tau1 <= float(self.tau(self.p.outlet_length)):
            self.px = sgn * self.p.outlet_length
            self.phase = GONE
            return h
        self.px = sgn * float(self.tau_inv(min(tau1, self._tau[0])))
        return h

    # ---- continuous form (module docstring) ------------------------------------------------
    @property
    def x(self) -> np.ndarray:
        return np.array([self.px, self.py, self.pz])

    @x.setter
    def x(self, value) -> None:
        self.px, self.py, self.pz = float(value[0]), float(value[1]), float(value[2])

    def state_nominal(self) -> np.ndarray:
        """Positions on the scale of 1 um (the trajectory is compared in um)."""
        return np.full(3, 1e-6)

    def discrete_state(self) -> np.ndarray:
        """(phase, time-of-flight output, resting on a wall): constant between events."""
        return np.array([float(self.phase), self.tof if math.isfinite(self.tof) else -1.0,
                         1.0 if self.resting else 0.0])

    # CasADi pieces shared by ``casadi_form`` and ``casadi_indicators``
    def _sx_g(self, r):
        """``g``: the PCHIP's cubic on each interval of |r| / W, 1 beyond the table."""
        import casadi as ca
        if self._g is None:
            return 1.0
        s_w = ca.fabs(r) / self.W
        knots, c = self._g.x, [ca.DM(row) for row in self._g.c]
        lo, hi = ca.DM(knots[:-1]), ca.DM(knots[1:])
        ds = s_w - lo
        poly = ((c[0] * ds + c[1]) * ds + c[2]) * ds + c[3]
        inside = (s_w >= lo) * ca.vertcat(s_w < hi[:-1], s_w <= hi[-1])
        return ca.sum1(inside * poly) + 1.0 - ca.sum1(inside)

    def _sx_arm_speed(self, q, lateral, depth):
        """``arm_speed``: U f(x, z) with the centre kept a cell radius from the walls."""
        import casadi as ca
        W, H, a = float(self.W), float(self.H), float(self.p.cell_radius)
        lat = ca.fmin(ca.fmax(lateral, -0.5 * W + a), 0.5 * W - a)
        zz = ca.fmin(ca.fmax(depth, -0.5 * H + a), 0.5 * H - a)
        return q / (W * H) * duct_ratio_sx(lat, zz, W, H, 60)

    def _sx_strain_factor(self, pz):
        """``strain_factor``: e(z)/e(0), linear in |z| / H on the 3D table (clamped at its end)."""
        import casadi as ca
        if self._ez is None:
            return 1.0
        zt, et = self._ez
        if len(zt) == 1:
            return float(et[0])
        return ca.pw_lin(ca.fmin(ca.fabs(pz) / self.H, float(zt[-1])), ca.DM(zt), ca.DM(et))

    def _symbols(self):
        import casadi as ca
        return ca.SX.sym("t"), ca.SX.sym("x", 3), ca.SX.sym("u", 5), ca.SX.sym("d", 3)

    def casadi_form(self):
        """f(t, x, u, d) -> (dx/dt, y) as CasADi SX, d = ``discrete_state()``."""
        import casadi as ca
        t, X, u, d = self._symbols()
        px, py, pz = X[0], X[1], X[2]
        e, xs, ys, q = u[0], u[1], u[2], u[3]
        phase, tof, resting = d[0], d[1], d[2]
        k = self._sx_strain_factor(pz)
        is_ = lambda ph: phase == ph  # noqa: E731
        # the arm speed V f(lateral, z) g(along / W) once: down the top arm (lateral x, along y) or
        # an outlet arm (lateral y, along x), selected by the phase (an SX if_else evaluates both
        # branches: two duct series were the form's largest cost, issue 14 session 14)
        outlet = is_(OUTLET)
        lateral, along = ca.if_else(outlet, py, px), ca.if_else(outlet, px, py)
        speed = self._sx_arm_speed(q, lateral, pz) * self._sx_g(along)
        v_arm, v_out = speed, speed * ca.sign(px)
        moving = ca.logic_or(ca.logic_or(is_(TRANSIT), is_(SADDLE)), is_(OUTLET))
        dx = ca.if_else(is_(SADDLE), k * e * (px - xs), ca.if_else(is_(OUTLET), v_out, 0.0))
        dy = ca.if_else(is_(SADDLE), -k * e * (py - ys), ca.if_else(is_(TRANSIT), -v_arm, 0.0))
        dz = ca.if_else(ca.logic_and(moving, resting == 0), -self.v_settle, 0.0)
        vx = ca.if_else(is_(SADDLE), e * (px - xs), ca.if_else(is_(OUTLET), v_out, 0.0))
        vy = ca.if_else(is_(SADDLE), -e * (py - ys), ca.if_else(is_(TRANSIT), -v_arm, 0.0))
        y = ca.vertcat(px, py, pz, vx, vy, phase, ca.if_else(is_(SADDLE), 1.0, 0.0), tof)
        return ca.Function(f"{self.name}_equations", [t, X, u, d], [ca.vertcat(dx, dy, dz), y],
                           ["t", "x", "u", "d"], ["dx", "y"])

    def _sx_handover(self, px, py, pz, e, ys, q):
        """The hand-over indicator (m): zero where the cell, moving down the arm, reaches the switch
        point of ``_switch_point`` (or the tau table's end 0.2 W), positive before.

        ``_switch_point`` is the largest zero y_sw in [ys + W/4, ys + 2 W] of the linear interpolant
        c_h of c(y) = V g(y) - e k (y - ys) on the nodes ys + (1/4 + j/100) W, j = 0 .. 175 (a
        node with c >= 0 at 2 W: y_sw = ys + 2 W; no node with c >= 0, or V, e <= 0: ys + W/4).
        Above y_sw c_h < 0, so on the way down py - y_sw and -c_h(py) / (e k) have the same sign
        until the first zero, which is the same point: the search over 176 nodes becomes c_h at the
        cell's own position, the two nodes around it found by ``floor``,

            z = min(S, py - 0.2 W),  S = r - V c_g(py) / (e k) for W/4 <= r = py - ys <= 2 W,
                                      S = r - 2 W above, r - W/4 below (and where V, e k <= 0),

        c_g the nodes' linear interpolant of g.  It differs from py - y_sw only after a zero, or
        where a new interval c_h >= 0 appears above a cell already below it (the grid search then
        jumps to hand over at once, with a jump in velocity; this one hands over where the speeds
        meet or at W/4)."""
        import casadi as ca
        W = float(self.W)
        nodes = np.linspace(0.25, 2.0, 176)
        dn = float(nodes[1] - nodes[0])
        V = self._sx_arm_speed(q, px, pz)
        ek = e * self._sx_strain_factor(pz)
        r = py - ys
        j = ca.fmin(ca.fmax(ca.floor((r / W - 0.25) / dn), 0.0), 174.0)
        n0 = ys + (0.25 + j * dn) * W
        n1 = ys + (0.25 + (j + 1.0) * dn) * W
        g0 = self._sx_g(n0)
        g_lin = g0 + (self._sx_g(n1) - g0) * (py - n0) / (n1 - n0)
        valid = ca.logic_and(V > 0, ek > 0)
        window = r - V * g_lin / ca.if_else(valid, ek, 1.0)
        S = ca.if_else(ca.logic_not(valid), r - 0.25 * W,
                       ca.if_else(r > 2.0 * W, r - 2.0 * W, ca.if_else(r < 0.25 * W, r - 0.25 * W, window)))
        return ca.fmin(S, py - float(self._grid[0]))

    def casadi_indicators(self):
        """z(t, x, u, d): (hand-over, arrival, saddle exit, outlet end, wall); a phase change at a
        zero, 1 where an indicator is off (``_sx_handover`` for the first)."""
        import casadi as ca
        t, X, u, d = self._symbols()
        px, py, pz = X[0], X[1], X[2]
        e, xs, ys, q = u[0], u[1], u[2], u[3]
        phase, tof, resting = d[0], d[1], d[2]
        is_ = lambda ph: phase == ph  # noqa: E731
        moving = ca.logic_or(ca.logic_or(is_(TRANSIT), is_(SADDLE)), is_(OUTLET))
        z0 = ca.if_else(is_(TRANSIT), self._sx_handover(px, py, pz, e, ys, q), 1.0)
        z1 = ca.if_else(ca.logic_and(ca.logic_or(is_(TRANSIT), is_(SADDLE)), tof < 0), py - self.y_arrive, 1.0)
        z2 = ca.if_else(is_(SADDLE), self.W - ca.fabs(px - xs), 1.0)
        z3 = ca.if_else(is_(OUTLET), self.p.outlet_length - ca.fabs(px), 1.0)
        # the wall the cell settles towards: z = -zlim (v_s > 0) or +zlim (v_s < 0)
        z4 = ca.if_else(ca.logic_and(moving, resting == 0), self._zlim() + math.copysign(1.0, self.v_settle) * pz,
                        1.0) if self.v_settle else 1.0
        return ca.Function(f"{self.name}_indicators", [t, X, u, d], [ca.vertcat(z0, z1, z2, z3, z4)])

    def _numeric_form(self):
        if self._form is None:
            self._form = self.casadi_form()
        return self._form

    def derivatives(self, t, x, u):
        return np.asarray(self._numeric_form()(t, x, u, self.discrete_state())[0], float).ravel()

    def outputs(self, t, x, u):
        return np.asarray(self._numeric_form()(t, x, u, self.discrete_state())[1], float).ravel()

    def event_indicators(self, t, x, u):
        """``casadi_indicators`` evaluated: (hand-over, arrival, saddle exit, outlet end, wall)."""
        if self._indicators is None:
            self._indicators = self.casadi_indicators()
        return np.asarray(self._indicators(t, x, u, self.discrete_state()), float).ravel()

    def state_event(self, t, x, u, which):
        x = np.array(x, float)
        e, xs, ys, q, _ = u
        if which[1]:
            self.tof = t - self.t_release
        if which[4]:
            x[2] = math.copysign(self._zlim(), -self.v_settle)
            self.resting = True
        if which[0] and self.phase == TRANSIT:
            self.phase = SADDLE
        elif which[2] and self.phase == SADDLE:
            x[0] = xs + math.copysign(self.W, x[0] - xs)
            self.phase = OUTLET
        elif which[3] and self.phase == OUTLET:
            x[0] = math.copysign(self.p.outlet_length, x[0])
            self.phase = GONE
        return x

    def compiled_time_event(self):
        """The release acts only where the ``release`` input (from outside the block) changes."""
        from cosim.masters.compiled_events import OnInputChange
        return OnInputChange(inputs=(_IN.index("release"),))

    def time_event(self, t, x, u):
        """The release: a rising edge of the ``release`` input puts a new cell at the junction."""
        rel = u[4]
        rising = rel >= 0.5 and self._release_prev < 0.5
        self._release_prev = rel
        if not rising:
            return x
        self.reset_cell()
        self.phase = TRANSIT
        self.t_release = t
        return self.x

    # ---- outputs ----------------------------------------------------------------------
    def velocity(self):
        e, xs, ys, q, _ = self.u
        if self.phase == TRANSIT:
            return 0.0, -self.arm_speed(q, self.px, self.pz) * float(self.g(self.py))
        if self.phase == SADDLE:
            return e * (self.px - xs), -e * (self.py - ys)
        if self.phase == OUTLET:
            return (math.copysign(1.0, self.px) * self.arm_speed(q, self.py, self.pz)
                    * float(self.g(self.px)), 0.0)
        return 0.0, 0.0

    def _update_outputs(self):
        if not hasattr(self, "phase"):
            return
        vx, vy = self.velocity()
        # the framework requires finite outputs: -1 is the documented "not yet known" sentinel
        tof = self.tof if math.isfinite(self.tof) else -1.0
        self.y[:] = [self.px, self.py, self.pz, vx, vy, self.phase,
                     1.0 if self.phase == SADDLE else 0.0, tof]

    # ---- rollback (small state) --------------------------------------------------------
    _STATE = ("px", "py", "pz", "phase", "t_release", "tof", "resting", "_release_prev", "t")

    def get_state(self):
        return ({k: getattr(self, k) for k in self._STATE}, self.u.copy(), self.du.copy(),
                self.y.copy())

    def set_state(self, state):
        d, u, du, y = state
        for k, v in d.items():
            setattr(self, k, v)
        self.u[:], self.du[:], self.y[:] = u, du, y

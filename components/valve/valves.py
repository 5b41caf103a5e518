"""Membrane micro valves driven by voice coils: ``MembraneValve`` and ``DualValve``.

Physics (thesis section 4.3, appendices G and H, section 5.4.2; DESIGN.md section 4)
------------------------------------------------------------------------------------
* Membrane: PDMS beam, stiffness k_mem from eq. 4.4-4.8 (components.valve.membrane); an optional
  guide spring k_s (parameter ``guide_spring``, not in the bench) adds in parallel:
  k = n k_mem + k_s (the sized actuator of components.valve.sizing needs one).  An optional
  preload F_0 (parameter ``spring_preload``, N along +x: a guide spring relaxed beyond the
  stroke, F_0 = k_s x_rest) adds a constant force, so m x'' = K_f i + F_0 - k x - ...; chosen
  as F_0 = k x_op + A_p p_op (components.valve.current_drive) the operating gap needs no coil
  force.  The integrator (CoilCore) carries F_0 as the equivalent pressure -F_0/A_p; the
  outputs book it back: work_pressure is the work on the fluid only, energy_stored includes
  the preload's potential -F_0 x.
* Actuator: voice coil + DAC + amplifier, L di/dt = V - R(T) i - K_b x',
  m x'' = K_f i - k x - c x' - A_p p_gauge (components.valve.voice_coil, which also holds the
  exact integrator ``CoilCore``).  x > 0 closes the valve.
* Gap: h = h0 - x (h0 = 200 um open, section 4.3.1), bounded below by the leak gap
  h_min = 2 um (assumed: residual roughness of the PDMS/PMMA seal; a closed valve then
  has the finite resistance R(h_min) ~ 7.5e15 Pa s/m^3, ~1e6 times the open value).
  The bound is a stiff, critically damped penalty contact at x = h0 - h_min.
* Valve resistance: rectangular duct of eq. 4.10 (Beebe et al. 2002) with H = h,
  W = 500 um (land width), L = 2.5 mm (land length):
      R = 12 mu L / (W H^3) [1 - (H/W) (192/pi^5) sum_{n odd} tanh(n pi W / (2H)) / n^5]^-1
  (valid for H <= W; for H > W the roles of W and H are swapped, the formula is symmetric
  in the physical duct).  The formula is the shared components.fluidics.hydraulics
  .rect_duct_resistance (written by the chip's engineer); valves.rect_duct_resistance wraps
  it (with a vectorised fallback of its own).
* DualValve (fig. 5.27, section 5.4.2): one actuator drives a nipple glued to two
  membranes; gap_left = h_c + x, gap_right = h_c - x (x > 0 closes the right outlet),
  h_c = 100 um at the centre (assumed: the single valve's 200 um stroke split in two),
  stiffness 2 k_mem, pressure force A_p (p_left - p_right) (each chamber's pressure opens
  its own gap).  The thesis claims the total outlet *area* stays constant; the total
  *conductance* G_l + G_r ~ (h_c + x)^3 + (h_c - x)^3 = 2 h_c^3 (1 + 3 (x/h_c)^2) is
  only constant to first order (x3.3 at full stroke with eq. 4.10, x4 for a pure cube
  law) — still much better than one
  throttled valve next to an open one (first-order variation), see the tests.

Two-way valve-fluid interface (DESIGN 4; thesis 4.3.1: "when the valve is closing the fluid
will leave the valve through the biggest hole"): the tip sweeps q_displaced = A_p dx/dt
(m^3/s, > 0 closing; dual: +A_p v into the right chamber, -A_p v into the left) into the
valve chamber of components.fluidics.chip, and the pressure on the tip is that chamber's
pressure (``p_gauge`` <- chip.p_chamber_*).  The same A_p carries force and volume, so the
work on the fluid, int A_p p v dt, is the chip's int p_chamber q_displaced dt.  Closing against
the chamber's resistance R_chamber costs a fluid damping A_p^2 R_chamber (~100-500 N s/m for
the 19.6 mm^2 tip at the operating gaps, against c ~ 2.6 N s/m structural): with a 1 ms
exchange that loop (m / A_p^2 R ~ 30 us) cannot be carried explicitly, so inside ``do_step``
the valve uses the chip's driving-point resistance (input ``R_chamber``, chip.R_chamber_*):
    p(s) = p_gauge + R_chamber (q_displaced(s) - q_displaced_sent),
exact for the resistive part, the slower compliance-driven part exchanged at the step
(interface-Jacobian coupling; only the deviation of R_chamber over a step is explicit).
In do_step the output q_displaced is the mean over the last step (A_p dx / dt), so the chip
integrates exactly the volume the tip swept; in the continuous form it is A_p v and the
monolithic master solves the coupling without this model (c_fluid = 0 there).  Leaving
``R_chamber`` and ``q_displaced`` unconnected gives the one-way model (a rigid membrane for
the fluid).  The membrane compliance A_p^2 / k of the chamber is the valve's own mechanics
seen through q_displaced; the quasi-static fidelity takes it as an implicit-Euler node
compliance behind R_chamber.

Fidelities: ``dynamic`` (default; full electromechanics integrated exactly, any step) and
``quasi_static`` (gap from the static force balance with the inputs at the step's end;
no inertia, no inductance, no back-EMF).  The ContinuousComponent form
(``derivatives``/``outputs``) gives the same model for a monolithic master (contact as the
same penalty; the DAC's hold on ``command`` declared by ``held_inputs``, applied by the master).

Signals (CONTRIBUTING.md): inputs ``command`` (V, DAC input), ``p_gauge`` (Pa, chamber
gauge pressure) and ``R_chamber`` (Pa s/m^3) (dual: ``_left``/``_right`` of both);
outputs ``gap`` (m) (dual: ``gap_left``/``gap_right``), ``q_displaced`` (m^3/s; dual
``_left``/``_right``), ``current`` (A), and position,
velocity, force, coil voltage/power, temperature, valve resistance(s), energy integrals.
SI units throughout.
"""
from __future__ import annotations

import math

import numpy as np

from cosim.component import ContinuousComponent, ParameterError, Status
from cosim.variables import input, output, parameter

from components.valve.membrane import Membrane
from components.valve.voice_coil import (ALPHA_CU, T_REF, CoilCore, CoilParams, get_actuator, load_drive,
                         I_, X_, V_, Q_)

_ODD = np.arange(1, 800, 2, dtype=float)


def _rect_duct_resistance_own(H, W=500e-6, L=2.5e-3, mu=1e-3):
    """Eq. 4.10, vectorised (fallback if components.fluidics.hydraulics is unavailable)."""
    H = np.asarray(H, dtype=float)
    a = np.minimum(H, W)
    b = np.maximum(H, W)
    r = a / b
    series = np.sum(np.tanh(np.multiply.outer(1.0 / r, _ODD * math.pi / 2)) / _ODD ** 5, axis=-1)
    corr = 1.0 - r * (192.0 / math.pi ** 5) * series
    out = 12.0 * mu * L / (b * a ** 3) / corr
    return float(out) if out.ndim == 0 else out


try:                                   # the project's shared formula (components/fluidics/hydraulics.py)
    from components.fluidics.hydraulics import rect_duct_resistance as _shared_rect_duct
except ImportError:                    # pragma: no cover
    _shared_rect_duct = None


def rect_duct_resistance(H, W=500e-6, L=2.5e-3, mu=1e-3):
    """Hydraulic resistance (Pa s/m^3) of a W x H rectangular duct of length L, eq. 4.10.

    Uses components.fluidics.hydraulics.rect_duct_resistance (shared with the chip network) when
    available, else the vectorised series above.
    """
    if _shared_rect_duct is None:
        return _rect_duct_resistance_own(H, W, L, mu)
    if np.ndim(H) == 0:
        return _shared_rect_duct(mu, L, W, float(H))
    return np.array([_shared_rect_duct(mu, L, W, float(h)) for h in np.ravel(H)]).reshape(np.shape(H))


def _common_parameters():
    return (
        parameter("actuator", "", "A12-17-000A", "catalogue name (components/data/actuators.yaml)", type="string"),
        parameter("catalogue", "", "", "actuator catalogue file ('' = packaged)", type="string"),
        parameter("drive_file", "", "", "DAC/amplifier defaults ('' = drive_tue_dacs.yaml)", type="string"),
        parameter("drive_mode", "", "voltage", "amplifier mode: voltage | current", type="string"),
        parameter("fidelity", "", "dynamic", "dynamic | quasi_static", type="string"),
        parameter("force_constant", "N/A", 0.0, "K_f override (0 = catalogue)", min=0.0, max=1000.0),
        parameter("resistance", "ohm", 0.0, "R at 25 C override (0 = catalogue)", min=0.0, max=1e4),
        parameter("inductance", "H", 0.0, "L override (0 = catalogue)", min=0.0, max=10.0),
        parameter("moving_mass", "kg", 0.0, "moving mass override (0 = catalogue)", min=0.0, max=10.0),
        parameter("resistance_factor", "1", 0.0, "R multiplier - 1 (0.125 = thesis 'hot' / tolerance)", min=-0.5, max=2.0),
        parameter("thermal", "", False, "coil I^2 R heating with the catalogue thermal resistance", type="boolean"),
        parameter("t_ambient", "K", T_REF, "ambient and initial coil temperature", min=200.0, max=500.0),
        parameter("dac_bits", "1", 0.0, "DAC bits (0 = drive file)", min=0.0, max=32.0),
        parameter("dac_update_rate", "Hz", -1.0, "DAC update rate (-1 = drive file, 0 = continuous)", min=-1.0, max=1e8),
        parameter("ideal_dac", "", False, "no quantisation", type="boolean"),
        parameter("amplifier_gain", "1", 0.0, "amplifier gain V/V or A/V (0 = drive file)", min=0.0, max=1000.0),
        parameter("membrane_E", "Pa", 1731e3, "PDMS Young's modulus (4.3.1)", min=1.0, max=1e11),
        parameter("membrane_thickness", "m", 300e-6, "membrane thickness (4.3.1)", min=1e-6, max=5e-3),
        parameter("membrane_span", "m", 10e-3, "free span (assumed, see membrane.py)", min=1e-4, max=0.1),
        parameter("membrane_width", "m", 10e-3, "beam width (assumed)", min=1e-4, max=0.1),
        parameter("tip_diameter", "m", 5e-3, "actuator tip (4.3.4)", min=1e-4, max=0.05),
        parameter("tip_model", "", "distributed", "distributed (eq. 4.4-4.8) | rigid", type="string"),
        parameter("pressure_area", "m^2", 0.0, "area the gauge pressure acts on (0 = tip area)", min=0.0, max=0.01),
        parameter("guide_spring", "N/m", 0.0, "guide/centring spring in parallel with the membrane(s), "
                  "relaxed at the open (dual: centre) position; 0 = none (bench). "
                  "cosim size-actuator's NLP needs ~2.1 kN/m for 95 Hz bandwidth", min=0.0, max=1e7),
        parameter("spring_preload", "N", 0.0, "constant guide-spring force towards closing (F_0 = k_s x_rest; "
                  "0 = none, bench); components.valve.current_drive chooses it for zero coil force at "
                  "the operating gap", min=-10.0, max=10.0),
        parameter("damping_ratio", "1", 0.05, "structural damping ratio of membrane+mass (assumed)", min=0.0, max=10.0),
        parameter("contact_stiffness", "N/m", 1e7, "leak-gap penalty stiffness", min=1.0, max=1e12),
        parameter("contact_damping_ratio", "1", 1.0, "contact damping ratio", min=0.0, max=10.0),
        parameter("gap_min", "m", 2e-6, "leak gap of a closed valve (assumed)", min=1e-9, max=1e-4),
        parameter("land_width", "m", 500e-6, "valve land width W (4.3.2)", min=1e-6, max=5e-3),
        parameter("land_length", "m", 2.5e-3, "valve land length L (4.3.2)", min=1e-6, max=0.05),
        parameter("viscosity", "Pa*s", 1e-3, "fluid viscosity (water, appendix G)", min=1e-4, max=10.0),
        parameter("initial_command", "V", float("nan"), "start in static equilibrium at this DAC command "
                  "and initial_p_gauge (NaN = start at x = 0): a valve set to its bias before the flow starts",
                  min=-100.0, max=100.0),
        parameter("initial_p_gauge", "Pa", 0.0, "effective pressure of that initial equilibrium", min=-1e6, max=1e6),
    )


_ENERGY_OUTPUTS = (
    output("energy_in", "J", 0.0, "electrical energy delivered to the coil", nominal=1e-10),
    output("energy_resistive", "J", 0.0, "I^2 R loss", nominal=1e-10),
    output("energy_damping", "J", 0.0, "mechanical damping + contact loss", nominal=1e-10),
    output("work_pressure", "J", 0.0, "work done on the fluid, int A_p p v dt", nominal=1e-10),
    output("energy_stored", "J", 0.0, "1/2 L i^2 + 1/2 m v^2 + elastic energy", nominal=1e-10),
)
_COIL_OUTPUTS = (
    output("current", "A", 0.0, "coil current", nominal=1e-4),
    output("position", "m", 0.0, "tip displacement (towards closing)", nominal=1e-6),
    output("velocity", "m/s", 0.0, "tip velocity", nominal=1e-4),
    output("force", "N", 0.0, "coil force K_f i", nominal=1e-4),
    output("coil_voltage", "V", 0.0, "voltage across the coil", nominal=1e-4),
    output("coil_power", "W", 0.0, "electrical power V i", nominal=1e-8),
    output("temperature", "K", T_REF, "coil temperature", nominal=1.0),
    output("dac_voltage", "V", 0.0, "quantised, held DAC output", nominal=1e-4),
)


class MembraneValve(ContinuousComponent):
    """One membrane valve with its voice coil and drive (the prototype; see module docstring)."""

    states = ("current", "position", "velocity", "temperature",
              "energy_in", "energy_resistive", "energy_damping", "work_pressure",
              "loop_integral")
    dual = False
    variables = _common_parameters() + (
        parameter("gap_open", "m", 200e-6, "open gap h0 (4.3.1)", min=1e-6, max=1e-3),
        input("command", "V", 0.0, "DAC input voltage"),
        input("p_gauge", "Pa", 0.0, "gauge pressure in the valve chamber (chip.p_chamber_*)", nominal=1.0),
        input("R_chamber", "Pa*s/m^3", 0.0, "chamber driving-point resistance (chip.R_chamber_*; 0 = one-way)"),
        output("gap", "m", 200e-6, "valve gap h = max(h0 - x, h_min)", nominal=1e-6),
        output("resistance_valve", "Pa*s/m^3", 0.0, "hydraulic resistance, eq. 4.10 with H = gap", nominal=1e10),
        output("q_displaced", "m^3/s", 0.0, "flow the tip sweeps into the chamber, A_p dx/dt (closing > 0)", nominal=1e-12, mean_over_step=True),
    ) + _COIL_OUTPUTS + _ENERGY_OUTPUTS

    # ---- set-up ----------------------------------------------------------------------
    def setup(self):
        p = self.p
        if p.fidelity not in ("dynamic", "quasi_static"):
            raise ParameterError("fidelity", p.fidelity, "must be 'dynamic' or 'quasi_static'")
        try:
            act = get_actuator(p.actuator, p.catalogue or None)
        except (KeyError, FileNotFoundError) as e:
            raise ParameterError("actuator", p.actuator, str(e)) from None
        self.actuator = act
        over = dict(mode=p.drive_mode, ideal_dac=bool(p.ideal_dac))
        if p.dac_bits > 0:
            over["bits"] = int(p.dac_bits)
        if p.dac_update_rate >= 0:
            over["update_rate"] = p.dac_update_rate
        try:
            drive = load_drive(p.drive_file or None, **over)
        except ValueError as e:
            raise ParameterError("drive_mode", p.drive_mode, str(e)) from None
        if p.amplifier_gain > 0:
            from dataclasses import replace
            drive = replace(drive, **({"voltage_gain": p.amplifier_gain} if drive.mode == "voltage"
                                      else {"transconductance": p.amplifier_gain}))
        self.drive = drive
        try:
            self.membrane = Membrane(p.membrane_E, p.membrane_thickness, p.membrane_span,
                                     p.membrane_width, p.tip_diameter, p.tip_model)
        except ValueError as e:
            raise ParameterError("membrane_span", p.membrane_span, str(e)) from None
        self.n_membranes = 2 if self.dual else 1
        self.k_mem = self.membrane.stiffness
        k = self.n_membranes * self.k_mem + p.guide_spring
        self.Kf = p.force_constant or act.force_constant
        self.R25 = p.resistance or act.resistance
        self.L = p.inductance or act.inductance
        self.m = p.moving_mass or act.moving_mass
        self.area = p.pressure_area or self.membrane.tip_area
        c = 2.0 * p.damping_ratio * math.sqrt(k * self.m)
        c_c = 2.0 * p.contact_damping_ratio * math.sqrt((k + p.contact_stiffness) * self.m)
        if self.dual:
            h_c = p.gap_centre
            if p.gap_min >= h_c:
                raise ParameterError("gap_min", p.gap_min, "must be smaller than gap_centre")
            contacts = ((+1.0, h_c - p.gap_min), (-1.0, h_c - p.gap_min))
        else:
            if p.gap_min >= p.gap_open:
                raise ParameterError("gap_min", p.gap_min, "must be smaller than gap_open")
            contacts = ((+1.0, p.gap_open - p.gap_min),)
        self.preload_pressure = p.spring_preload / self.area     # F_0 as an equivalent pressure along -x
        R = self._R_of_T(p.t_ambient)
        K_p, K_i = drive.loop_gain(self.L, self.R25) if drive.mode == "current" else (0.0, 0.0)
        self.core = CoilCore(CoilParams(L=self.L, R=R, Kf=self.Kf, m=self.m, k=k, c=c,
                                        area=self.area, k_c=p.contact_stiffness, c_c=c_c,
                                        x_contact=contacts, mode=drive.mode, K_p=K_p, K_i=K_i))
        self.R_th = act.thermal_resistance
        self.C_th = act.thermal_capacitance
        self.x = self.initial_state()
        self.x[3] = p.t_ambient
        if math.isfinite(p.initial_command):
            z = self.core.equilibrium(drive.amplifier(drive.quantise(p.initial_command)),
                                      p.initial_p_gauge - self.preload_pressure)
            self.core.z = z
            self.x[0], self.x[1], self.x[2], self.x[8] = z[I_], z[X_], 0.0, z[Q_]
        self._dac = 0.0
        self._k_dac = 0              # index of the next DAC update instant
        self._stepped = False        # False: continuous form (no DAC hold, q_displaced = A_p v)
        self._q_mean = 0.0           # q_displaced along +x, mean over the last do_step
        self._E0 = self.core.stored_energy()
        self._x_start = self.x[1]

    def _R_of_T(self, T):
        return self.R25 * (1.0 + self.p.resistance_factor) * (1.0 + ALPHA_CU * (T - T_REF))

    # ---- helpers ---------------------------------------------------------------------
    def _p_eff(self, u):
        """Pressure whose force -A p_eff acts along +x."""
        if self.dual:
            return u[2] - u[1]          # p_right - p_left
        return u[1]

    def _R_eff(self, u):
        """Chamber resistance seen by A_p v along +x (dual: both chambers in series)."""
        r = [u[3], u[4]] if self.dual else [u[2]]
        return float(sum(ri for ri in r if math.isfinite(ri) and ri > 0))

    def _p_source(self, u, R_eff):
        """p_eff without the swept flow's own share R_chamber q_displaced (sent last step), the
        preload F_0 included as the pressure -F_0 / A_p."""
        return self._p_eff(u) - R_eff * self._q_mean - self.preload_pressure

    def _dp_eff(self):
        return self._p_eff(self.du)

    def _latch(self, u):
        self._dac = self.drive.quantise(float(u[0]))

    def _gaps(self, x):
        if self.dual:
            h_c, hm = self.p.gap_centre, self.p.gap_min
            return max(h_c + x, hm), max(h_c - x, hm)
        return (max(self.p.gap_open - x, self.p.gap_min),)

    def _sync_x(self):
        z = self.core.z
        self.x[0], self.x[1], self.x[2] = z[I_], z[X_], z[V_]
        self.x[4:8] = self.core.energy
        self.x[8] = z[Q_]

    # ---- stepping ----------------------------------------------------------------------
    def _do_step(self, t, dt):
        if dt <= 0:
            return Status.OK
        core, drive = self.core, self.drive
        end = t + dt
        self._stepped = True
        # the state may have been set from outside (set_state, a monolithic run): sync in
        core.z[I_], core.z[X_], core.z[V_], core.z[Q_] = self.x[0], self.x[1], self.x[2], self.x[8]
        core.energy[:] = self.x[4:8]
        x_start = self.x[1]
        R_eff = self._R_eff(self.u)
        core.set_fluid_damping(float(f"{self.area ** 2 * R_eff:.3g}"))   # 3 digits: cached flows
        if self.p.fidelity == "quasi_static":
            u = self.input_at(dt)
            self._latch(u)
            d = drive.amplifier(self._dac)
            z = core.equilibrium(d, self._p_source(u, R_eff), x_start, dt)
            self._thermal(core.prm.R * z[I_] ** 2, dt)
            core.z = z
            self._sync_x()
            self._q_mean = self.area * (self.x[1] - x_start) / dt
            return Status.OK if np.all(np.isfinite(core.z)) else Status.DISCARD
        Td = 1.0 / drive.update_rate if drive.update_rate > 0 else None
        tau_th = self.R_th * self.C_th
        t_cur = t
        if Td is None:
            self._latch(self.u)
        while t_cur < end - 1e-12 * max(dt, 1e-9):
            t_stop = end
            if Td is not None:
                t_next = self._k_dac * Td
                if t_next <= t_cur + 1e-9 * Td:
                    self._latch(self.input_at(max(t_next, t) - t))
                    self._k_dac = max(self._k_dac + 1, math.floor(t_cur / Td + 1e-9) + 1)
                    t_next = self._k_dac * Td
                t_stop = t_next if t_next < end - 1e-9 * Td else end
            if self.p.thermal:
                t_stop = min(t_stop, t_cur + tau_th / 50.0)
            H = t_stop - t_cur
            if Td is not None and abs(H - Td) < 1e-9 * Td:
                H = Td
            d = drive.amplifier(self._dac)
            s = t_cur - t
            ER0 = core.energy[1]
            core.advance(H, d, self._p_source(self.input_at(s), R_eff), self._dp_eff())
            if self.p.thermal:
                self._thermal((core.energy[1] - ER0) / H, H)
            t_cur = t_stop
        self._sync_x()
        self._q_mean = self.area * (self.x[1] - x_start) / dt
        if not (np.all(np.isfinite(core.z)) and np.all(np.isfinite(core.energy))):
            return Status.DISCARD
        return Status.OK

    def _thermal(self, P, h):
        if not self.p.thermal:
            return
        T_amb = self.p.t_ambient
        tau = self.R_th * self.C_th
        e = math.exp(-h / tau)
        T = self.x[3]
        self.x[3] = T_amb + (T - T_amb) * e + P * self.R_th * (1.0 - e)
        R_new = self._R_of_T(self.x[3])
        if abs(R_new - self.core.prm.R) > 1e-4 * R_new:
            self.core.set_resistance(R_new)

    # ---- outputs -----------------------------------------------------------------------
    def _update_outputs(self):
        self.y[:] = self.outputs(self.t, self.x, self.u)

    def _common_out(self, x, d):
        i, pos, v, T = x[0], x[1], x[2], x[3]
        z = self.core.z.copy()
        z[I_], z[X_], z[V_], z[3], z[Q_] = i, pos, v, d, x[8]
        V = self.core.coil_voltage(z)
        F0_dx = self.p.spring_preload * (pos - self._x_start)     # work of the preload
        stored = self.core.stored_energy(z) - self._E0 - F0_dx
        return [i, pos, v, self.Kf * i, V, V * i, T, self._dac,
                x[4], x[5], x[6], x[7] + F0_dx, stored]

    def _q_displaced(self, x):
        """A_p dx/dt along +x: the last step's mean when stepped, A_p v in the continuous form."""
        return self._q_mean if self._stepped else self.area * x[2]

    def _drive_now(self, u):
        """Held DAC value when stepped by do_step; the continuous form quantises u (held by the master)."""
        if not self._stepped:
            self._dac = self.drive.quantise(float(u[0]))
        return self.drive.amplifier(self._dac)

    def outputs(self, t, x, u):
        d = self._drive_now(u)
        gap, = self._gaps(x[1])
        R = rect_duct_resistance(gap, self.p.land_width, self.p.land_length, self.p.viscosity)
        return np.array([gap, R, self._q_displaced(x)] + self._common_out(x, d))

    # ---- continuous form -----------------------------------------------------------------
    def state_nominal(self):
        """Scales of the states for error control: 1 mA, 1 um (a gap tolerance well under the
        200 um stroke), 1 um/ms, 1 K, 1 nJ for the energy integrals, 1 uA s for the loop integral."""
        return np.array([1e-3, 1e-6, 1e-3, 1.0, 1e-9, 1e-9, 1e-9, 1e-9, 1e-6])

    def held_inputs(self):
        """The DAC's zero-order hold on ``command`` at its update rate (none when continuous)."""
        rate = self.drive.update_rate
        return {"command": 1.0 / rate} if rate > 0 and self.p.fidelity == "dynamic" else {}

    def casadi_form(self):
        """The same continuous form as CasADi expressions (components.valve.valve_equations)."""
        if self.dual:
            return None
        from components.valve.valve_equations import valve_function
        return valve_function(self)

    def derivatives(self, t, x, u):
        """dx/dt of the states (continuous form: DAC quantised; its hold is the master's, ``held_inputs``)."""
        core = self.core
        core.set_resistance(self._R_of_T(x[3]))
        core.set_fluid_damping(0.0)           # the monolithic solve carries the whole chamber pressure
        d = self.drive.amplifier(self.drive.quantise(float(u[0])))
        p = self._p_eff(u) - self.preload_pressure
        di, dx, dv, dq = core.rhs(x[0], x[1], x[2], d, p, x[8])
        z = core.z.copy()
        z[I_], z[X_], z[V_], z[3], z[Q_] = x[0], x[1], x[2], d, x[8]
        V = core.coil_voltage(z)
        n_act = len(core.modeset(z))
        P_R = core.prm.R * x[0] ** 2
        dT = (P_R - (x[3] - self.p.t_ambient) / self.R_th) / self.C_th if self.p.thermal else 0.0
        return np.array([di, dx, dv, dT, V * x[0], P_R,
                         (core.prm.c + core.prm.c_c * n_act) * x[2] ** 2, self.area * p * x[2], dq])


class DualValve(MembraneValve):
    """The linear dual valve of fig. 5.27: one actuator, two membranes, two outlets."""

    dual = True
    variables = _common_parameters() + (
        parameter("gap_centre", "m", 100e-6, "each gap at the centre position (assumed)", min=1e-6, max=1e-3),
        input("command", "V", 0.0, "DAC input voltage (> 0 closes the right outlet)"),
        input("p_gauge_left", "Pa", 0.0, "gauge pressure in the left valve chamber"),
        input("p_gauge_right", "Pa", 0.0, "gauge pressure in the right valve chamber"),
        input("R_chamber_left", "Pa*s/m^3", 0.0, "left chamber driving-point resistance (0 = one-way)"),
        input("R_chamber_right", "Pa*s/m^3", 0.0, "right chamber driving-point resistance (0 = one-way)"),
        output("gap_left", "m", 100e-6, "left gap h_c + x (>= h_min)", nominal=1e-6),
        output("gap_right", "m", 100e-6, "right gap h_c - x (>= h_min)", nominal=1e-6),
        output("resistance_left", "Pa*s/m^3", 0.0, "left valve resistance, eq. 4.10", nominal=1e10),
        output("resistance_right", "Pa*s/m^3", 0.0, "right valve resistance, eq. 4.10", nominal=1e10),
        output("conductance_total", "m^3/(Pa*s)", 0.0, "1/R_left + 1/R_right", nominal=1e-10),
        output("q_displaced_left", "m^3/s", 0.0, "flow swept into the left chamber (-A_p dx/dt)", nominal=1e-12, mean_over_step=True),
        output("q_displaced_right", "m^3/s", 0.0, "flow swept into the right chamber (+A_p dx/dt)", nominal=1e-12, mean_over_step=True),
    ) + _COIL_OUTPUTS + _ENERGY_OUTPUTS

    def outputs(self, t, x, u):
        d = self._drive_now(u)
        gl, gr = self._gaps(x[1])
        Rl, Rr = (rect_duct_resistance(g, self.p.land_width, self.p.land_length, self.p.viscosity)
                  for g in (gl, gr))
        q = self._q_displaced(x)
        return np.array([gl, gr, Rl, Rr, 1.0 / Rl + 1.0 / Rr, -q, q] + self._common_out(x, d))

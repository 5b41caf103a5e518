"""Hydraulic network of the cross-slot chip with its tubing and outlet valves (one component).

Topology (thesis 4.2, fig. 4.3/4.6; appendix G; signal conventions in CONTRIBUTING.md)::

    q_main -> [pump_main] --R_tube--> [inlet] --R_split + R_arm(L_arm - L_T)--> [top] --R_arm(L_T)--> [centre]
                                         \\--R_split + R_arm(L_arm)------------------------------->  [centre]
    q_cell -> [pump_cell] --R_tube--> [cell_in] --R_cell_channel--> [top]
    [centre] --R_arm(L_arm)--> [valve_left] --R_in + R_gap/2--> [chamber_left] --R_gap/2 + R_out--> atmosphere
                                                                      ^ q_displaced_left (membrane)
    (the same on the right; atmosphere = the open tumbler, 0 Pa gauge)

* the chip inlet hole splits into two equal 1 mm x 1 mm channels (4.2), which narrow into
  the top (+y) and bottom (-y) inlet arms of width W (depth = W by default, 4.2);
* the cell channel (T-junction, 100 um, the milling tool's minimum, same depth as the main
  channel; 4.2) joins the top arm L_T = 3 mm before the centre (4.2);
* arm length 6 mm: appendix G uses a 12.5 mm path inlet + midsection + outlet for the
  500 um chip, i.e. (12.5 mm - W)/2 per arm;
* each outlet arm ends at a membrane valve: a gap h over a 2.5 mm x 500 um land (4.3.1,
  4.3.2), R_gap = eq. 4.10 with H = max(h, leak gap), between the valve's inlet hole
  (0.5 mm, towards the arm; Poiseuille R_in) and its outlet hole (1 mm, to the open tumbler at
  0 Pa; R_out) (4.3.1; hole length = plate thickness, assumed 2 mm; 0 = no hole);
* the valve pushes fluid (two-way coupling, DESIGN 4): the membrane tip sweeps
  q_displaced = A_p dx/dt (positive when closing) into the chamber under the land.  It is
  injected at the land's midpoint, the gap resistance split R_gap/2 | R_gap/2 around it: for a
  source spread uniformly along a slit whose two ends are at equal pressure this lumped T gives
  exactly the continuum split (half to each end), and without swept flow the midpoint pressure
  is the mean pressure on the land, i.e. the pressure that loads the tip (it over-states the
  slit's own resistance to the swept flow, R_gap/4 against R_gap/12 of the continuum).  The
  chamber node is algebraic here; the membrane's compliance A_p^2 / k is supplied by the valve
  component through q_displaced (its mechanics), so it is not counted twice.  Outputs
  ``p_chamber_*`` (the pressure on the tip) and ``R_chamber_*`` = d p_chamber / d q_displaced
  at frozen compliance pressures (the instantaneous driving-point resistance, which a valve
  uses to integrate the fluid damping A_p^2 R_chamber implicitly inside its own step);
* rectangular channels use the converged full series of eq. 4.10, tubes Poiseuille with the
  REAL bore (1 mm inner diameter, r = 0.5 mm; see components.fluidics.tubing).

Compliances (node capacitances, m^3/Pa): each tube is lumped as a Pi section, half of its
wall compliance (thick-walled Lame tube, components.fluidics.hydraulics) at each end; the pump end
adds the syringe/plunger compliance and an optional trapped air bubble (isothermal,
V / p_abs); the chip (PMMA, rigid) adds ``chip_compliance`` at the centre node (0 by
default; use it e.g. for a PDMS chip).  Nodes without compliance are algebraic and are
eliminated exactly (Schur complement), so the ODE only has the physical time constants:

    C_c dp_c/dt = B_c q - G_cc p_c - G_ca p_a ,   G_aa p_a = B_a q - G_ac p_c

``CompliantChipNetwork`` is the same network with two more inputs, extra node compliances
(``compliance_main``, ``compliance_cell``, added at the pump-fed nodes; e.g. a trapped bubble from components.fluidics.bubble:TubingBubble
whose isothermal C(p) is pressure dependent).  They enter the cache key like the gaps;
volume_stored = sum C p uses the compliance of the current step, so a compliance that
changes during a run conserves volume only to the size of its change times p.

``PressureFedChip`` is the same network without its tubing: the inlet and cell-inlet nodes are
boundaries at input pressures (the downstream node of components.fluidics.tubing:PiTubing, a
state) and it outputs the flows it draws, ``q_in_main``/``q_in_cell``.  With two one-segment
PiTubings it has exactly the nodes, resistances and compliances of the lumped network
(``include_tubing``), so the ODE is the same (the main job's assembly, components.device:STRETCHER).

The network is linear for held gaps; ``_do_step`` integrates it exactly with the augmented
matrix exponential, pump flows held or linearly
extrapolated (``du``), gaps held at their value extrapolated to the step's midpoint.
The exponential is evaluated through the symmetric modal decomposition of the RC network
(components.fluidics.hydraulics.RCStepper: phi functions per mode, no scaling-and-squaring of a
stiff matrix); decompositions are cached per gap pair and step matrices per dt.  The outflow volumes and the pumped volume are
integrator states of the same exponential, so

    volume_pumped + volume_displaced = volume_out + volume_stored

holds to round-off at any step 1e-6 .. 1 s, also at the leak gap (volume_displaced = the
integral of q_displaced_left + q_displaced_right as received; volume_out = what left through
the outlet holes).  ``work_displaced`` = int (p_chamber_left q_displaced_left + ...) dt, the
work the membranes do on the liquid: exact for q_displaced held over the step (the valve's
step-mean output), midpoint otherwise.

Flow near the centre (planar extension about the stagnation point, DESIGN 4):

    strain_rate  = alpha * U / W,  U = (q_outlet_left + q_outlet_right) / 2 / (W * depth)
    (q_outlet_* = the flow along the outlet ARMS, centre -> valve: what the cross slot sees)
    x_stagnation = dxs * W * (q_outlet_right - q_outlet_left) / (q_outlet_right + q_outlet_left)
    y_stagnation = dys * W * (q_arm_top - q_arm_bottom) / (q_arm_top + q_arm_bottom)

The accumulated extension (Hencky strain of a fluid element held at the stagnation point)

    strain = int strain_rate dt = alpha / (2 W^2 depth) (volume_out - volume_displaced)

is exact from the integrator states: the valve nodes and chambers downstream of the centre are
algebraic, so the outlet arms carry q_outlet_left + q_outlet_right = d volume_out/dt -
d volume_displaced/dt.  A level's mean strain rate is its change over the level's time, which
samples of strain_rate at the master's events do not give (they miss the pump micro-steps'
pulses between events: 0.6 % low at the main job's top level, issue 14 session 13).

alpha, dxs, dys come from components.fluidics.crossslot_flow.load_coefficients(W) (2D Stokes FEM)
when that module is available and the parameters are not given.  Fallback defaults:

* alpha = 1.5: a 2D Poiseuille arm has a centre-line velocity 1.5 U that falls to 0 over a
  distance of order W at the stagnation point, e ~ 1.5 U / W; numerical studies of
  sharp-cornered cross slots report alpha of order 1-2 (e.g. Haward, Biomicrofluidics 10,
  043401 (2016), review of stagnation-point extensional devices).  An estimate, not a fit.
* dxs = dys = -1/3: with a parabolic inlet profile, a fraction (1 + eps)/2 of the flow
  leaving by the right outlet moves the dividing streamline by -eps W / 3 (for small eps),
  i.e. the stagnation point moves away from the outlet that draws more (and away from the
  stronger inlet).  An estimate of the far-field dividing-streamline shift.
"""
from __future__ import annotations

import dataclasses
import math
from collections import OrderedDict

import numpy as np

from cosim.component import ContinuousComponent, ParameterError, Status
from cosim.variables import input, output, parameter

from components.fluidics import hydraulics as hy

ALPHA_DEFAULT = 1.5
DXS_DEFAULT = -1.0 / 3.0
DYS_DEFAULT = -1.0 / 3.0

# node indices of the full network
PM, PC, INLET, CELL_IN, TOP, CENTRE, VL, VR = range(8)
NODE_NAMES = ("pump_main", "pump_cell", "inlet", "cell_in", "top", "centre", "valve_left", "valve_right")
N_IN = 4            # q_main, q_cell, q_displaced_left, q_displaced_right
GROUND = -1


def load_flow_coefficients(width: float):
    """(alpha, dxs, dys, source) from components.fluidics.crossslot_flow if present, else defaults."""
    try:
        from components.fluidics import crossslot_flow  # noqa: WPS433 (optional, written by another engineer)
        c = crossslot_flow.load_coefficients(width)
        return (float(c["alpha"]), float(c["dxs_d_outlet_imbalance"]),
                float(c["dys_d_inlet_imbalance"]), "components.fluidics.crossslot_flow")
    except Exception:  # module absent, data missing or keys renamed: fall back, say so
        return ALPHA_DEFAULT, DXS_DEFAULT, DYS_DEFAULT, "defaults (components.fluidics.chip)"


_OUT = ("p_inlet", "p_centre", "p_valve_left", "p_valve_right", "q_outlet_left", "q_outlet_right",
        "q_arm_top", "q_arm_bottom", "strain_rate", "x_stagnation", "y_stagnation",
        "volume_stored", "volume_out", "p_pump_main", "p_pump_cell", "q_cell_channel",
        "volume_pumped", "R_valve_left", "R_valve_right", "p_chamber_left", "p_chamber_right",
        "R_chamber_left", "R_chamber_right", "volume_displaced", "work_displaced", "strain")
_GAPS = ("gap_left", "gap_right", "q_displaced_left", "q_displaced_right")


class ChipNetwork(ContinuousComponent):
    """Tubing + channel network + outlet valves of the cross-slot chip (see module doc)."""

    boundary_nodes: tuple = ()      # nodes at an input pressure (PressureFedChip)
    output_rows = None              # a subclass's outputs: these rows of _OUT, then the inflows

    variables = (
        # cross slot (thesis 4.2, appendix G)
        parameter("width", "m", 500e-6, "cross-slot arm width W (50/100/200/500 um; 4.2)", min=1e-6, max=5e-3),
        parameter("depth", "m", 0.0, "channel depth (0 = equal to width, 4.2)", min=0.0, max=5e-3),
        parameter("arm_length", "m", 6.0e-3, "length of each arm, inlet/outlet to centre (app. G: 12.5 mm path)", min=0.0, max=0.1),
        parameter("junction_distance", "m", 3.0e-3, "T-junction to centre along the top arm (4.2)", min=0.0, max=0.1),
        parameter("split_width", "m", 1.0e-3, "inlet split channels, width = depth (4.2)", min=0.0, max=5e-3),
        parameter("split_length", "m", 10e-3, "length of each split channel (assumed; fig. 4.6 not dimensioned)", min=0.0, max=0.2),
        parameter("cell_channel_width", "m", 100e-6, "T-junction channel width (4.2: 100 um tool)", min=0.0, max=5e-3),
        parameter("cell_channel_length", "m", 5e-3, "T-junction channel length (assumed)", min=0.0, max=0.1),
        parameter("viscosity", "Pa*s", hy.WATER_VISCOSITY, "liquid viscosity (water/PBS, app. G)", min=1e-4, max=10.0),
        # valves (4.3.1, 4.3.2)
        parameter("valve_land_length", "m", 2.5e-3, "valve land length (4.3.1)", min=0.0, max=0.05),
        parameter("valve_land_width", "m", 500e-6, "valve land width (4.3.2)", min=0.0, max=5e-3),
        parameter("valve_inlet_hole_diameter", "m", 0.5e-3, "valve inlet hole, towards the arm (4.3.1)", min=1e-6,
                  max=0.02),
        parameter("valve_outlet_hole_diameter", "m", 1.0e-3, "valve outlet hole, to the tumbler (4.3.1)", min=1e-6,
                  max=0.02),
        parameter("valve_hole_length", "m", 2e-3, "length of both holes (plate thickness, assumed; 0 = none)", min=0.0,
                  max=0.05),
        parameter("leak_gap", "m", 1e-6, "smallest effective valve gap (closed-valve leak)", min=1e-9, max=1e-4),
        parameter("gap_left_default", "m", 200e-6, "left gap when the input is not connected (NaN)", min=0.0, max=1e-3),
        parameter("gap_right_default", "m", 200e-6, "right gap when the input is not connected (NaN)", min=0.0, max=1e-3),
        # tubing (4.5) and compliances
        parameter("include_tubing", "", True, "model the pump tubing inside the chip network", type="boolean"),
        parameter("tube_inner_diameter", "m", 1e-3, "silicone tube bore (4.5)", min=0.0, max=0.02),
        parameter("tube_outer_diameter", "m", 4e-3, "silicone tube outside diameter (4.5)", min=0.0, max=0.05),
        parameter("tube_length_main", "m", 0.1, "main pump tubing length (app. G estimate 100 mm)", min=0.0, max=10.0),
        parameter("tube_length_cell", "m", 0.1, "cell pump tubing length (assumed = main)", min=0.0, max=10.0),
        parameter("tube_youngs_modulus", "Pa", 1.5e6, "silicone rubber E (1-3 MPa)", min=1.0, max=1e12),
        parameter("tube_poisson", "1", 0.49, "silicone Poisson ratio", min=0.0, max=0.4999),
        parameter("tube_ends", "", "plane_strain", "Lame end condition: plane_strain|plane_stress", type="string"),
        # 10 mL plastic syringe barrel 8e-14 (thin-wall 2 pi a^3 L/(E t): a 7.3 mm, L 50 mm, t 1 mm,
        # E 1.5 GPa).  Its rubber plunger seal adds ~2.45e-13 (face A h / E: A = 10 mL / 50 mm =
        # 2e-4 m^2, h 3 mm, E 2.45 MPa = Shore A 50 by Gent's 1958 relation; estimate): not in the
        # default, which loses the shortened capture of tests/test_hold_and_ramp.py (issue 15 report)
        parameter("syringe_compliance_main", "m^3/Pa", 8e-14,
                  "10 mL plastic syringe barrel, thin-wall estimate (+2.45e-13 with the rubber plunger seal)",
                  min=0.0, max=1e-9),
        parameter("syringe_compliance_cell", "m^3/Pa", 8e-14, "cell syringe (10 mL plastic, 5.1.3), as main",
                  min=0.0, max=1e-9),
        parameter("air_volume_main", "m^3", 0.0, "trapped air at the main pump end (isothermal)", min=0.0, max=1e-4),
        parameter("air_volume_cell", "m^3", 0.0, "trapped air at the cell pump end (isothermal)", min=0.0, max=1e-4),
        parameter("inlet_compliance", "m^3/Pa", 0.0, "extra compliance at each chip inlet hole (needed > 0 without tubing)", min=0.0, max=1e-9),
        parameter("chip_compliance", "m^3/Pa", 0.0, "chip compliance lumped at the centre (PDMS chip; PMMA ~ 0)", min=0.0, max=1e-9),
        parameter("p_atm", "Pa", hy.P_ATM, "atmospheric pressure (air compliance V/p_abs)", min=1.0, max=1e6),
        # cross-slot flow coefficients (NaN = from components.fluidics.crossslot_flow or defaults)
        parameter("alpha", "1", float("nan"), "centre strain rate e = alpha U / W", min=0.1, max=100.0),
        parameter("dxs_d_outlet_imbalance", "1", float("nan"), "x_s / W per unit outlet imbalance", min=-10.0, max=10.0),
        parameter("dys_d_inlet_imbalance", "1", float("nan"), "y_s / W per unit inlet imbalance", min=-10.0, max=10.0),
        input("q_main", "m^3/s", 0.0, "main pump flow"),
        input("q_cell", "m^3/s", 0.0, "cell pump flow"),
        input("gap_left", "m", float("nan"), "left valve gap (NaN = gap_left_default)"),
        input("gap_right", "m", float("nan"), "right valve gap (NaN = gap_right_default)"),
        input("q_displaced_left", "m^3/s", 0.0, "flow the left membrane sweeps into its chamber (closing > 0)"),
        input("q_displaced_right", "m^3/s", 0.0, "flow the right membrane sweeps into its chamber (closing > 0)"),
        output("p_inlet", "Pa", 0.0, "gauge pressure at the chip inlet hole", depends_on=_GAPS, nominal=10.0),
        output("p_centre", "Pa", 0.0, "gauge pressure at the cross-slot centre", depends_on=_GAPS, nominal=10.0),
        output("p_valve_left", "Pa", 0.0, "gauge pressure before the left valve", depends_on=_GAPS, nominal=10.0),
        output("p_valve_right", "Pa", 0.0, "gauge pressure before the right valve", depends_on=_GAPS, nominal=10.0),
        output("q_outlet_left", "m^3/s", 0.0, "flow along the left outlet arm (centre -> valve)", depends_on=_GAPS, nominal=1e-12),
        output("q_outlet_right", "m^3/s", 0.0, "flow along the right outlet arm (centre -> valve)", depends_on=_GAPS, nominal=1e-12),
        output("q_arm_top", "m^3/s", 0.0, "flow into the centre from the top (+y) arm", depends_on=_GAPS, nominal=1e-12),
        output("q_arm_bottom", "m^3/s", 0.0, "flow into the centre from the bottom (-y) arm", depends_on=_GAPS, nominal=1e-12),
        output("strain_rate", "1/s", 0.0, "centre extension rate alpha U/W", depends_on=_GAPS, nominal=1.0),
        output("x_stagnation", "m", 0.0, "stagnation point x (outlet axis)", depends_on=_GAPS, nominal=1e-7),
        output("y_stagnation", "m", 0.0, "stagnation point y (inlet axis)", depends_on=_GAPS, nominal=1e-7),
        output("volume_stored", "m^3", 0.0, "sum C p over the compliances", nominal=1e-13),
        output("volume_out", "m^3", 0.0, "volume that left through both valve outlet holes since t=0", nominal=1e-13),
        output("p_pump_main", "Pa", 0.0, "gauge pressure at the main syringe", depends_on=_GAPS, nominal=10.0),
        output("p_pump_cell", "Pa", 0.0, "gauge pressure at the cell syringe", depends_on=_GAPS, nominal=10.0),
        output("q_cell_channel", "m^3/s", 0.0, "flow through the T-junction channel into the top arm", depends_on=_GAPS, nominal=1e-12),
        output("volume_pumped", "m^3", 0.0, "integral of q_main + q_cell since t=0", nominal=1e-13),
        output("R_valve_left", "Pa*s/m^3", 0.0, "left valve resistance", depends_on=("gap_left",), nominal=1e10),
        output("R_valve_right", "Pa*s/m^3", 0.0, "right valve resistance", depends_on=("gap_right",), nominal=1e10),
        output("p_chamber_left", "Pa", 0.0, "gauge pressure in the left valve chamber (on the tip)", depends_on=_GAPS, nominal=10.0),
        output("p_chamber_right", "Pa", 0.0, "gauge pressure in the right valve chamber (on the tip)", depends_on=_GAPS, nominal=10.0),
        output("R_chamber_left", "Pa*s/m^3", 0.0, "d p_chamber_left / d q_displaced_left, compliances frozen",
               depends_on=_GAPS[:2], nominal=1e9),
        output("R_chamber_right", "Pa*s/m^3", 0.0, "d p_chamber_right / d q_displaced_right, compliances frozen",
               depends_on=_GAPS[:2], nominal=1e9),
        output("volume_displaced", "m^3", 0.0, "integral of q_displaced_left + q_displaced_right", nominal=1e-13),
        output("work_displaced", "J", 0.0, "work of the membranes on the liquid, int p_chamber q_displaced dt", nominal=1e-12),
        output("strain", "1", 0.0, "accumulated extension int strain_rate dt (the Hencky strain at the centre)", nominal=1.0),
    )

    # ---- set-up ---------------------------------------------------------------------
    def setup(self):
        p = self.p
        if p.width <= 0:
            raise ParameterError("width", p.width, "arm width must be positive")
        self.W = p.width
        self.D = p.depth if p.depth > 0 else p.width
        if p.junction_distance > p.arm_length:
            raise ParameterError("junction_distance", p.junction_distance, "T-junction must lie on the top arm")
        mu = p.viscosity
        R_arm = lambda L: hy.rect_duct_resistance(mu, L, self.W, self.D) if L > 0 else 0.0  # noqa: E731
        R_split = hy.rect_duct_resistance(mu, p.split_length, p.split_width, p.split_width) if p.split_length > 0 else 0.0
        R_cell = hy.rect_duct_resistance(mu, p.cell_channel_length, p.cell_channel_width, self.D)
        if p.valve_hole_length > 0:
            R_in = hy.poiseuille_tube_resistance(mu, p.valve_hole_length, p.valve_inlet_hole_diameter / 2)
            R_out = hy.poiseuille_tube_resistance(mu, p.valve_hole_length, p.valve_outlet_hole_diameter / 2)
        else:
            R_in = R_out = 0.0
        C = np.zeros(len(NODE_NAMES))
        edges = []  # (i, j, R) fixed resistances
        self.resistances = {"split": R_split, "arm": R_arm(p.arm_length),
                            "arm_below_junction": R_arm(p.junction_distance),
                            "arm_above_junction": R_arm(p.arm_length - p.junction_distance),
                            "cell_channel": R_cell, "valve_inlet_hole": R_in, "valve_outlet_hole": R_out}
        self.compliances = {}
        nodes = self._feeds(C, edges)
        C[CENTRE] = p.chip_compliance
        edges += [(INLET, TOP, R_split + R_arm(p.arm_length - p.junction_distance)),
                  (TOP, CENTRE, R_arm(p.junction_distance)),
                  (INLET, CENTRE, R_split + R_arm(p.arm_length)),
                  (CELL_IN, TOP, R_cell),
                  (CENTRE, VL, R_arm(p.arm_length)),
                  (CENTRE, VR, R_arm(p.arm_length))]
        for i, j, R in edges:
            if not R > 0:
                raise ParameterError("arm_length", p.arm_length, "every channel needs a positive length")
        # reindex to the active nodes
        idx = {n: k for k, n in enumerate(nodes)}
        self.nodes = nodes
        self.idx = idx
        n = len(nodes)
        self.C_all = C[nodes]
        self.G0 = np.zeros((n, n))
        for i, j, R in edges:
            self._stamp(self.G0, idx[i], idx[j], 1.0 / R)
        self.Bq = np.zeros((n, N_IN))
        self.bnd = [idx[node] for node in self.boundary_nodes]
        for k, node in enumerate(self.source_nodes):
            if node not in self.boundary_nodes:
                self.Bq[idx[node], k] = 1.0
        inner = np.ones(n, bool)
        inner[self.bnd] = False
        self.comp = np.flatnonzero((self.C_all > 0) & inner)
        self.alg = np.flatnonzero((self.C_all <= 0) & inner)
        self.state_nodes = [nodes[k] for k in self.comp]
        self.states = tuple(f"p_{NODE_NAMES[k]}" for k in self.state_nodes) + \
            ("volume_out_left", "volume_out_right", "volume_pumped", "volume_displaced", "work_displaced")
        self.nc = len(self.comp)
        self.edges = edges
        # flow coefficients
        vals = [p.alpha, p.dxs_d_outlet_imbalance, p.dys_d_inlet_imbalance]
        if any(not math.isfinite(v) for v in vals):
            fa, fx, fy, src = load_flow_coefficients(self.W)
            self.coefficient_source = src if all(not math.isfinite(v) for v in vals) else f"parameters + {src}"
            vals = [v if math.isfinite(v) else f for v, f in zip(vals, (fa, fx, fy))]
        else:
            self.coefficient_source = "parameters"
        self.alpha, self.dxs, self.dys = vals
        self.strain_per_volume = self.alpha / (2.0 * self.W ** 2 * self.D)   # strain_rate per outlet-arm flow
        self._sys_cache: OrderedDict = OrderedDict()
        self.x = np.zeros(self.nc + 5)

    def _feeds(self, C, edges) -> list:
        """The pump feeds: the tubing's nodes, resistances and compliances (``include_tubing``)
        or the pump-fed inlet nodes alone; sets ``source_nodes`` and returns the active nodes."""
        p = self.p
        mu = p.viscosity
        a, b = p.tube_inner_diameter / 2, p.tube_outer_diameter / 2
        if not 0 < a < b:
            raise ParameterError("tube_inner_diameter", p.tube_inner_diameter, "need 0 < inner < outer diameter")
        try:
            C_tm = hy.thick_tube_compliance(a, b, p.tube_length_main, p.tube_youngs_modulus, p.tube_poisson, p.tube_ends)
            C_tc = hy.thick_tube_compliance(a, b, p.tube_length_cell, p.tube_youngs_modulus, p.tube_poisson, p.tube_ends)
        except ValueError as exc:
            raise ParameterError("tube_ends", p.tube_ends, str(exc)) from None
        R_tm = hy.poiseuille_tube_resistance(mu, p.tube_length_main, a)
        R_tc = hy.poiseuille_tube_resistance(mu, p.tube_length_cell, a)
        C_air_m = hy.air_compliance(p.air_volume_main, p.p_atm)
        C_air_c = hy.air_compliance(p.air_volume_cell, p.p_atm)
        if p.include_tubing:
            if p.tube_length_main <= 0 or p.tube_length_cell <= 0:
                raise ParameterError("tube_length_main", p.tube_length_main,
                                     "tube lengths must be positive (or include_tubing: false)")
            C[PM] = p.syringe_compliance_main + C_air_m + C_tm / 2
            C[PC] = p.syringe_compliance_cell + C_air_c + C_tc / 2
            C[INLET] = C_tm / 2 + p.inlet_compliance
            C[CELL_IN] = C_tc / 2 + p.inlet_compliance
            edges += [(PM, INLET, R_tm), (PC, CELL_IN, R_tc)]
            self.source_nodes = (PM, PC)
            nodes = list(range(len(NODE_NAMES)))
        else:
            C[INLET] = p.inlet_compliance + p.syringe_compliance_main + C_air_m
            C[CELL_IN] = p.inlet_compliance + p.syringe_compliance_cell + C_air_c
            self.source_nodes = (INLET, CELL_IN)
            nodes = [INLET, CELL_IN, TOP, CENTRE, VL, VR]
        if C[self.source_nodes[0]] <= 0 or C[self.source_nodes[1]] <= 0:
            raise ParameterError("inlet_compliance", p.inlet_compliance,
                                 "the nodes the pumps feed need a positive compliance (keeps outputs free of q feedthrough)")
        self.resistances.update(tube_main=R_tm, tube_cell=R_tc)
        self.compliances.update(tube_main=C_tm, tube_cell=C_tc, air_main=C_air_m, air_cell=C_air_c,
                                syringe_main=p.syringe_compliance_main, syringe_cell=p.syringe_compliance_cell)
        return nodes

    # ---- the linear system for given gaps -----------------------------------------------
    @staticmethod
    def _stamp(G, a, b, g):
        """Add conductance g between nodes a and b (b < 0: to atmosphere)."""
        G[a, a] += g
        if b >= 0:
            G[b, b] += g
            G[a, b] -= g
            G[b, a] -= g

    def gaps(self, u, s: float = 0.0, du=None):
        g = np.array([u[2], u[3]], float)
        if du is not None:
            g = g + np.nan_to_num(np.array([du[2], du[3]], float)) * s
        d = (self.p.gap_left_default, self.p.gap_right_default)
        return tuple(float(gi) if math.isfinite(gi) else di for gi, di in zip(g, d))

    @staticmethod
    def flows_in(u) -> np.ndarray:
        """The network's source flows [q_main, q_cell, q_displaced_left, q_displaced_right] (NaN = 0)."""
        return np.nan_to_num(np.asarray([u[0], u[1], u[4], u[5]], float))

    def extra_compliance(self, u) -> tuple[float, float]:
        c = [float(u[6]), float(u[7])] if len(u) > 7 else [0.0, 0.0]
        return tuple(ci if math.isfinite(ci) and ci > 0 else 0.0 for ci in c)

    def system(self, gl: float, gr: float, extra: tuple[float, float] = (0.0, 0.0)):
        """Reduced system for held gaps (and extra compliances): stepper and output maps."""
        key = (gl, gr, extra)
        hit = self._sys_cache.get(key)
        if hit is not None:
            self._sys_cache.move_to_end(key)
            return hit
        p, idx, R = self.p, self.idx, self.resistances
        Rl = hy.valve_resistance(gl, p.viscosity, p.valve_land_length, p.valve_land_width, p.leak_gap)
        Rr = hy.valve_resistance(gr, p.viscosity, p.valve_land_length, p.valve_land_width, p.leak_gap)
        # chamber in the middle of the land, R1 = R_in + R_gap/2 towards the arm, R2 = R_gap/2 +
        # R_out to the tumbler (module doc).  The series node is eliminated by hand: the valve
        # is R1 + R2 from the arm end to atmosphere, a share w = R2/(R1 + R2) of q_displaced
        # enters the arm end and 1 - w leaves directly, p_chamber = w p_valve + R1 R2/(R1 + R2) q_d
        # (a Schur solve through the two 1e16 leak halves loses ~1e-9 of the leak flow)
        R1 = (R["valve_inlet_hole"] + 0.5 * Rl, R["valve_inlet_hole"] + 0.5 * Rr)
        R2 = (R["valve_outlet_hole"] + 0.5 * Rl, R["valve_outlet_hole"] + 0.5 * Rr)
        Rv = [a + b for a, b in zip(R1, R2)]
        w = [b / r for b, r in zip(R2, Rv)]
        G = self.G0.copy()
        Bq = self.Bq.copy()
        for side, node in enumerate((VL, VR)):
            G[idx[node], idx[node]] += 1.0 / Rv[side]
            Bq[idx[node], 2 + side] = w[side]
        c, a = self.comp, self.alg
        n = len(self.nodes)
        # all node pressures p = Pc p_c + Pq q (a boundary pressure enters as the source -G[:, b] p_b)
        Pc = np.zeros((n, self.nc))
        Pq = np.zeros((n, N_IN))
        Pc[c, np.arange(self.nc)] = 1.0
        for k, j in enumerate(self.bnd):
            Bq[:, k] = -G[:, j]
            Pq[j, k] = 1.0
        if len(a):
            Gaa = G[np.ix_(a, a)]
            Pc[a] = -np.linalg.solve(Gaa, G[np.ix_(a, c)])
            Pq[a] = np.linalg.solve(Gaa, Bq[a])
        C_all = self.C_all.copy()
        C_all[idx[self.source_nodes[0]]] += extra[0]
        C_all[idx[self.source_nodes[1]]] += extra[1]
        Cc = C_all[c]
        # C_c dp_c/dt = -G_red p_c + K q   (G_red the symmetric Schur complement)
        G_red = G[np.ix_(c, c)] + G[np.ix_(c, a)] @ Pc[a]
        K = Bq[c] - G[np.ix_(c, a)] @ Pq[a]
        # chamber pressures and outflows (through the holes) as rows over (p_c, q)
        ch_p, ch_u, out_p, out_u = [], [], [], []
        for side, node in enumerate((VL, VR)):
            direct = np.zeros(N_IN)
            direct[2 + side] = 1.0
            ch_p.append(w[side] * Pc[idx[node]])
            ch_u.append(w[side] * Pq[idx[node]] + R1[side] * w[side] * direct)
            out_p.append(Pc[idx[node]] / Rv[side])
            out_u.append(Pq[idx[node]] / Rv[side] + (1.0 - w[side]) * direct)
        # the flows the boundary nodes deliver into the network, rows over (p_c, q)
        in_p = np.array([G[j] @ Pc for j in self.bnd]).reshape(len(self.bnd), self.nc)
        in_u = np.array([G[j] @ Pq for j in self.bnd]).reshape(len(self.bnd), N_IN)
        # integrated rows: outflows, pumped (inflow) and displaced flow, chamber pressures
        pumped_p, pumped_u = (in_p.sum(0), in_u.sum(0)) if self.bnd else (np.zeros(self.nc), [1.0, 1.0, 0.0, 0.0])
        Hp = np.vstack([out_p, pumped_p, np.zeros(self.nc), ch_p])
        Hu = np.vstack([out_u, pumped_u, [0.0, 0.0, 1.0, 1.0], ch_u])
        A = -(0.5 * (G_red + G_red.T)) / Cc[:, None] if self.nc else np.zeros((0, 0))
        B = K / Cc[:, None]
        sysd = {"A": A, "B": B, "Hp": Hp, "Hu": Hu, "Pc": Pc, "Pq": Pq, "Rl": Rl, "Rr": Rr, "Cc": Cc,
                "R_chamber": (ch_u[0][2], ch_u[1][3]), "rc": (Cc, G_red, K, Hp, Hu),
                "inflow": (in_p, in_u)}
        self._sys_cache[key] = sysd
        if len(self._sys_cache) > 16:
            self._sys_cache.popitem(last=False)
        return sysd

    def time_constants(self, gap_left=None, gap_right=None) -> np.ndarray:
        """Time constants -1/lambda of the pressure dynamics at the given gaps (s), sorted."""
        gl = self.p.gap_left_default if gap_left is None else gap_left
        gr = self.p.gap_right_default if gap_right is None else gap_right
        return self.stepper(gl, gr).time_constants()

    def stepper(self, gl: float, gr: float, extra: tuple[float, float] = (0.0, 0.0)) -> hy.RCStepper:
        """The exact modal stepper of the network for held gaps (built on first use: the
        continuous form, evaluated at new gaps in every right-hand side, never needs it)."""
        s = self.system(gl, gr, extra)
        if "stepper" not in s:
            s["stepper"] = hy.RCStepper(*s["rc"])
        return s["stepper"]

    def state_nominal(self) -> np.ndarray:
        """Pressures on a 1 Pa scale; volumes (out, pumped, displaced) on the scale of 1 s of
        1 uL/min (1.7e-11 m^3), the displacement work on 1 Pa x that volume (J)."""
        return np.r_[np.ones(self.nc), np.full(5, 1.7e-11)]

    # ---- continuous form -----------------------------------------------------------------
    def casadi_form(self):
        from components.fluidics.chip_equations import chip_function
        return chip_function(self)

    def derivatives(self, t, x, u):
        s = self.system(*self.gaps(u), self.extra_compliance(u))
        q = self.flows_in(u)
        pc = x[:self.nc]
        rates = s["Hp"] @ pc + s["Hu"] @ q          # volume rates, then the chamber pressures
        work = rates[4] * q[2] + rates[5] * q[3]
        return np.concatenate([s["A"] @ pc + s["B"] @ q, rates[:4], [work]])

    def outputs(self, t, x, u):
        gl, gr = self.gaps(u)
        s = self.system(gl, gr, self.extra_compliance(u))
        q = self.flows_in(u)
        pc = x[:self.nc]
        P = np.zeros(len(NODE_NAMES))
        P[self.nodes] = s["Pc"] @ pc + s["Pq"] @ q
        p_ch = s["Hp"][4:] @ pc + s["Hu"][4:] @ q
        R = self.resistances
        q_l = (P[CENTRE] - P[VL]) / R["arm"]
        q_r = (P[CENTRE] - P[VR]) / R["arm"]
        q_top = (P[TOP] - P[CENTRE]) / R["arm_below_junction"]
        q_bot = (P[INLET] - P[CENTRE]) / (R["split"] + R["arm"])
        q_cellch = (P[CELL_IN] - P[TOP]) / R["cell_channel"]
        U = 0.5 * (q_l + q_r) / (self.W * self.D)
        e = self.alpha * U / self.W
        tiny = 1e-30
        so = q_l + q_r
        si = q_top + q_bot
        # |imbalance| > 1: an arm carries flow INTO the centre (a closing membrane can push
        # back more than the pumps deliver); the linear coefficient no longer applies and
        # the stagnation point is held at its extreme
        imb_out = float(np.clip((q_r - q_l) / so, -1.0, 1.0)) if so > tiny else 0.0
        imb_in = float(np.clip((q_top - q_bot) / si, -1.0, 1.0)) if si > tiny else 0.0
        stored = float(s["Cc"] @ pc)
        n = self.nc
        y = np.array([P[INLET], P[CENTRE], P[VL], P[VR], q_l, q_r, q_top, q_bot, e,
                      self.dxs * self.W * imb_out, self.dys * self.W * imb_in,
                      stored, x[n] + x[n + 1], P[self.source_nodes[0]], P[self.source_nodes[1]],
                      q_cellch, x[n + 2], s["Rl"], s["Rr"], *p_ch, *s["R_chamber"],
                      x[n + 3], x[n + 4], self.strain_per_volume * (x[n] + x[n + 1] - x[n + 3])])
        if self.output_rows is None:
            return y
        in_p, in_u = s["inflow"]
        return np.r_[y[self.output_rows], in_p @ pc + in_u @ q]

    # ---- exact step ---------------------------------------------------------------------
    def _do_step(self, t, dt):
        if dt <= 0:
            return Status.OK
        gl, gr = self.gaps(self.u, 0.5 * dt, self.du)
        stepper = self.stepper(gl, gr, self.extra_compliance(self.u))
        q0, dq = self.flows_in(self.u), self.flows_in(self.du)
        p1, integ = stepper.step(self.x[:self.nc], q0, dq, dt)
        q_mid = q0 + 0.5 * dt * dq
        work = q_mid[2] * integ[4] + q_mid[3] * integ[5]    # exact for held q_displaced
        x_new = np.concatenate([p1, self.x[self.nc:self.nc + 4] + integ[:4], [self.x[-1] + work]])
        if not np.all(np.isfinite(x_new)):
            return Status.DISCARD
        self.x = x_new
        return Status.OK


assert ChipNetwork.output_names() == _OUT


class CompliantChipNetwork(ChipNetwork):
    """ChipNetwork with extra pump-node compliances as inputs (e.g. a trapped bubble)."""

    variables = ChipNetwork.variables + (
        input("compliance_main", "m^3/Pa", 0.0, "extra compliance at the main pump node, e.g. "
              "components.fluidics.bubble:TubingBubble (NaN = 0)"),
        input("compliance_cell", "m^3/Pa", 0.0, "extra compliance at the cell pump node (NaN = 0)"),
    )


assert CompliantChipNetwork.input_names()[:6] == ChipNetwork.input_names()

_FEED_PARAMETERS = ("include_tubing", "tube_inner_diameter", "tube_outer_diameter", "tube_length_main",
                    "tube_length_cell", "tube_youngs_modulus", "tube_poisson", "tube_ends",
                    "syringe_compliance_main", "syringe_compliance_cell", "air_volume_main", "air_volume_cell",
                    "inlet_compliance", "p_atm")
_BOUNDARY = ("p_main", "p_cell")


def _pressure_fed_variables() -> tuple:
    """ChipNetwork's variables with the pressure inlets in place of the flow inlets and the tubing."""
    out = []
    for v in ChipNetwork.variables:
        if v.name in _FEED_PARAMETERS or v.name in ("p_pump_main", "p_pump_cell", "q_cell"):
            continue
        if v.name == "q_main":
            out += [input("p_main", "Pa", 0.0, "gauge pressure at the chip inlet hole (the main tubing's p_out)"),
                    input("p_cell", "Pa", 0.0, "gauge pressure at the cell inlet (the cell tubing's p_out)")]
        elif v.name == "volume_pumped":
            out.append(dataclasses.replace(v, description="integral of q_in_main + q_in_cell since t=0"))
        elif v.depends_on == _GAPS:
            out.append(dataclasses.replace(v, depends_on=_GAPS + _BOUNDARY))
        else:
            out.append(v)
    deps = _GAPS + _BOUNDARY
    return tuple(out) + (
        output("q_in_main", "m^3/s", 0.0, "flow the chip draws from the main tubing", depends_on=deps, nominal=1e-12),
        output("q_in_cell", "m^3/s", 0.0, "flow the chip draws from the cell tubing", depends_on=deps, nominal=1e-12))


class PressureFedChip(ChipNetwork):
    """The chip network fed at its two inlets by pressures (the tubings' downstream node, a state
    of components.fluidics.tubing:PiTubing); outputs the flows it draws.

    Same network as ChipNetwork without its tubing: the inlet and cell-inlet nodes are
    boundary nodes at the input pressures p_b, the other nodes are algebraic (or compliant at
    the centre with ``chip_compliance``), eliminated as in ChipNetwork with the boundary as a
    source, G_aa p_a = B_a q_d - G_ac p_c - G_ab p_b.  The inflows q_in = G_b. p (the currents the
    boundaries deliver) have direct feedthrough from p_b, which is a state upstream: no
    algebraic loop.  ``volume_pumped`` integrates the inflows, so the chip's own balance
    volume_pumped + volume_displaced = volume_out + volume_stored holds to round-off, and with
    the tubings' volume_in = volume_out + volume_stored the device's holds across the interface.
    """

    variables = _pressure_fed_variables()
    boundary_nodes = (INLET, CELL_IN)
    output_rows = [i for i, name in enumerate(_OUT) if name not in ("p_pump_main", "p_pump_cell")]

    def _feeds(self, C, edges) -> list:
        self.source_nodes = (INLET, CELL_IN)
        return [INLET, CELL_IN, TOP, CENTRE, VL, VR]


assert PressureFedChip.input_names() == ("p_main", "p_cell") + ChipNetwork.input_names()[2:]
assert PressureFedChip.output_names() == tuple(_OUT[i] for i in PressureFedChip.output_rows) + ("q_in_main", "q_in_cell")


def summarise(results: dict, scenario=None) -> dict:
    """Scenario summary hook: volume balance and flow-split figures from recorded series.

    ``results`` maps "component.variable" (and possibly "time"/"t") to arrays.  Missing
    series are skipped, so the hook works for any scenario that records chip outputs.
    """
    out = {}

    def get(name):
        for key in (f"chip.{name}", name):
            if key in results:
                return np.asarray(results[key], float)
        return None

    pumped, vout, vst = get("volume_pumped"), get("volume_out"), get("volume_stored")
    vdis = get("volume_displaced")
    if pumped is not None and vout is not None and vst is not None and abs(pumped[-1]) > 0:
        into = pumped[-1] + (vdis[-1] if vdis is not None else 0.0)
        out["volume_balance_rel_error"] = float(abs(into - vout[-1] - vst[-1]) / abs(pumped[-1]))
    ql, qr = get("q_outlet_left"), get("q_outlet_right")
    t = next((np.asarray(results[k], float) for k in ("time", "t") if k in results), None)
    if ql is not None and qr is not None:
        if t is not None and len(t) > 2 and t[-1] > t[0]:
            sel = t >= t[-1] - 1.0  # last second: averages over the pump's pulse train
            qlm, qrm = float(np.mean(ql[sel])), float(np.mean(qr[sel]))
        else:
            qlm, qrm = float(ql[-1]), float(qr[-1])
        out["q_outlet_left_last_s_mean"] = qlm
        out["q_outlet_right_last_s_mean"] = qrm
        if qlm + qrm != 0:
            out["outlet_imbalance_last_s"] = (qrm - qlm) / (qrm + qlm)
    return out

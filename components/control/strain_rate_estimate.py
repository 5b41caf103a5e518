"""Online strain-rate estimate: the commanded pump flows through the commissioned chip model.

A real controller does not know the strain rate at the stagnation point; it knows what it
commanded.  The pumps (follow mode) deliver the commanded flows q_main, q_cell; the chip
network (tubing compliance, resistances, thesis 4.5 / 5.1 / appendix G) filters them into
the outlet flows, and the centre strain rate follows from the cross-slot Stokes coefficient
(DESIGN.md section 4 "Chip"):

    e = alpha U / W,   U = (q_outlet_left + q_outlet_right) / (2 W D)

This module runs a private copy of :class:`components.fluidics.chip.ChipNetwork` with the
device's chip parameters, driven by the commanded flows (held over each frame, as the
pumps hold them) and with both valves at the commissioned bias gap, and reads its strain
rate.  In steady state e = alpha (q_main + q_cell) / (2 W^2 D) exactly; during a flow step
the estimate follows the chip's compliance modes (the main job's 100 mm tubing: 1.5 s and
0.24 s), not a guessed lag.

With the gaps held the chip is linear and time-invariant, C dp/dt = -G p + K q, so the model
is stepped exactly by the chip's own modal stepper, p(t + dt) = Phi(dt) p + Gamma(dt) q (held
flows; Phi, Gamma cached per dt rounded to 1 ps), and e = c_p . p + c_q . q is the chip's
strain-rate output as a row, taken once from the chip's output map by linearity (its value
at unit states and flows).  This is the chip's own step and output without their per-call
overhead (1.9 ms of a 60 fps frame, issue 14).

Two models, both "the commanded flows through the commissioned device":

* :class:`StrainRateEstimator`: the chip alone, both gaps held at the commissioned bias gap
  (``flow_model_gap``).  Exact while the gaps stay there; it is not exact on a climb.
* :class:`ValveChipStrainRateEstimator` (``flow_model_valve``): the chip with both two-way
  membrane valves at the bias command, starting as the device does (chip at rest, both tips
  at rest at the commissioned gap ``flow_model_gap``), common mode (delta = 0), the coupling
  of components.valve.plant_response: the chamber pressure p_ch loads each tip, m dv/dt =
  K_f i + F_0 - k x - A_p p_ch (+ contact), the gap g = h0 - x sets the outlet resistance
  (R ~ 1/g^3, thesis 4.3), and the swept flow A_p dx/dt enters the chamber node.  A climb
  raises p_ch, the membranes retract along their slow mode (tau = A_p^2 R_ch / k ~ 13-25 s)
  and the swept volume delays that, but the gaps open by 3.5 um over the 500 fps envelope's
  climb (30.2 -> 33.7 um), the outlet resistance falls and the tubings discharge faster: the
  true e leads the chip-only copy by 6-9 % (scenarios/results/envelope.md, session 8, "the e
  estimate on a climb", where each part is isolated).

  The coupled ODE dX/dt = f(X, q) is nonlinear only through the gaps (R(g) and the bilinear
  G(g) p; at fixed gaps it is affine in the pressures, currents, velocities and flows).  It is
  stepped by an affine model about a centre (X_c, q_c) where f and e are evaluated exactly,

      dX/dt = f_c + J (X - X_c) + B_q (q - q_c),   e = e_c + c_X . (X - X_c) + c_q . (q - q_c),

  exactly over each frame under the held flows (zero-order hold: X(t + dt) = X_c + Phi (X -
  X_c) + P B_q (q - q_c) + P f_c, Phi = exp(J dt), P = int_0^dt exp(J s) ds, one augmented
  matrix exponential per frame length, cached; the step and the output together are one
  (n + 1)-square matrix per frame length, flows and centre acting on (X - X_c, 1), so a frame
  is one matrix-vector product).  One Jacobian J, B_q, c_X, c_q (central
  differences at the start state) serves the whole run; the centre moves (one evaluation of
  the nonlinear forms) when a gap has moved RECENTRE_GAP = 0.2 um or e by 10 % since the last
  centre, and at least once a second.  So the model's error is the Taylor remainder inside that region plus J's mismatch
  there, not a discretisation of the flow or gap: on the 500 fps climb it stays within 0.5 %
  of the nonlinear forms integrated by Radau (tests; the chip-only copy is 6-9 % low there),
  about 80 centres on that climb (~1 ms each) and the per-frame cost of the chip-only copy
  between them (scenarios/results/envelope.md, session 9).  In a hold the centres are Newton steps
  towards f = 0, where e is the cross-slot value alpha q / (2 W^2 D) (the outflow equals the
  inflow).

Assumptions and errors: the valves' differential motion (the control action) changes the
total outlet resistance only to second order (it is antisymmetric about the bias) and is
ignored; a pump's step quantisation and accuracy (+-0.35 %, thesis 4.5) and any mismatch of
the commissioned chip parameters are model error.  The estimate is checked against the
device's true strain rate in the tests (a held full-device run), never fed from it.
"""
from __future__ import annotations

import math

import numpy as np

from cosim.component import ParameterError
from cosim.units import UnitError, parse_quantity


def _parameters(params: dict, where: str, cls) -> dict:
    """``cls``'s parameters in SI: scenario strings like '100 um' parsed with its units, numbers
    taken as SI (cosim.scenario.parse_parameters would refuse a bare number)."""
    units = {v.name: v.unit for v in cls.variables if v.causality.name == "PARAMETER"}
    out = {}
    for key, value in (params or {}).items():
        if key not in units:
            raise ParameterError(f"{where}.{key}", value, f"not a {cls.__name__} parameter")
        if isinstance(value, str) and units[key] not in ("", "1"):
            try:
                value = parse_quantity(value, units[key])
            except UnitError as exc:
                raise ParameterError(f"{where}.{key}", value, str(exc)) from exc
        out[key] = value
    return out


class StrainRateEstimator:
    """e_hat(t) from the commanded flows through a copy of the chip network."""

    def __init__(self, chip_parameters: dict, bias_gap: float):
        from components.fluidics.chip import ChipNetwork

        if not bias_gap > 0.0:
            raise ParameterError("flow_model_gap", bias_gap, "the valves' gap at the bias must be > 0")
        self.chip = ChipNetwork(name="flow_model", **_parameters(chip_parameters, "flow_model", ChipNetwork))
        self.gap = float(bias_gap)
        self.t = 0.0
        self.q = np.zeros(2)
        self.value = 0.0
        self._stepper = self.chip.stepper(self.gap, self.gap)
        self._p = self.chip.x[:self.chip.nc].copy()
        self._row_p, self._row_q = self._strain_rate_row()

    def _strain_rate_row(self) -> tuple[np.ndarray, np.ndarray]:
        """(c_p, c_q) of the chip's strain-rate output e = c_p . p + c_q . (q_main, q_cell) at
        the held gaps (the output map is linear in the state and the flows)."""
        chip, nc = self.chip, self.chip.nc
        chip.set_inputs(dict(q_main=0.0, q_cell=0.0, gap_left=self.gap, gap_right=self.gap))
        u = chip.u.copy()
        names, k = chip.input_names(), chip.output_names().index("strain_rate")
        x = np.zeros_like(chip.x)

        def e(i_state=None, i_input=None):
            xi, ui = x.copy(), u.copy()
            if i_state is not None:
                xi[i_state] = 1.0
            if i_input is not None:
                ui[names.index(i_input)] = 1.0
            return float(chip.outputs(0.0, xi, ui)[k])
        e0 = e()
        return (np.array([e(i_state=i) - e0 for i in range(nc)]),
                np.array([e(i_input=n) - e0 for n in ("q_main", "q_cell")]))

    @property
    def per_flow(self) -> float:
        """Steady d e / d q (total inflow): alpha / (2 W^2 D) [1/m^3]."""
        c = self.chip
        return c.alpha / (2.0 * c.W ** 2 * c.D)

    def advance(self, t: float) -> float:
        """Integrate the model to ``t`` under the flows commanded since the last call."""
        if t > self.t:
            m = self._stepper.matrices(round(t - self.t, 12))
            self._p = m["Phi"] @ self._p + m["G1"][:, :2] @ self.q
            self.t = t
            self.value = float(self._row_p @ self._p + self._row_q @ self.q)
        return self.value

    def command(self, q_main: float, q_cell: float) -> None:
        """The flows the pumps are told to deliver from now on."""
        self.q = np.array([q_main, q_cell], float)


class ValveChipStrainRateEstimator(StrainRateEstimator):
    """e_hat(t) from the commanded flows through the chip with its two membrane valves held at
    the bias command (the two-way valves' gaps and swept volume included): the nonlinear model
    stepped by a re-centred affine model with one Jacobian (module docstring)."""

    RECENTRE_GAP = 0.2e-6                     # [m] gap movement that re-centres the affine model
    RECENTRE_RATIO = 1.1                      # e ratio that re-centres it ...
    E_FLOOR = 1.0                             # [1/s] ... counted from this floor (the start is at rest)
    RECENTRE_AGE = 1.0                        # [s] and at least this often (a hold's steady state exact)
    _log_ratio = math.log(RECENTRE_RATIO)

    def __init__(self, chip_parameters: dict, valve_parameters: dict, bias_command: float, start_gap: float):
        from components.fluidics.chip import ChipNetwork
        from components.valve.plant_response import Assembly
        from components.valve.valves import MembraneValve

        chip = _parameters(chip_parameters, "flow_model", ChipNetwork)
        valve = _parameters(valve_parameters, "flow_model_valve", MembraneValve)
        if not start_gap > 0.0:
            raise ParameterError("flow_model_gap", start_gap, "the valves' gap at the bias must be > 0")
        self.asm = Assembly(chip, valve, 0.0, 0.0, float(bias_command), True)
        self.chip = self.asm.chip
        self._k = self.chip.output_names().index("strain_rate")
        self._x = [self.asm.nc + k * self.asm.nv + 1 for k in range(2)]       # the tip positions in X
        self.t = 0.0
        self.q = np.zeros(2)
        self.start_gap = float(start_gap)
        self.value = 0.0
        self._c = None              # the centre (set by start)
        self._D = None              # (X - X_c, 1): the state's deviation from the centre, augmented
        self.recentred = 0

    def _evaluate(self, X: np.ndarray) -> tuple[np.ndarray, float]:
        """(dX/dt, e) of the coupled nonlinear continuous forms at X under the flows asm.q."""
        asm = self.asm
        xc, xv = asm.unpack(X)
        return asm.evaluate(X, 0.0)[0], float(self.chip.outputs(0.0, xc, asm.chip_inputs(xv))[self._k])

    def _linearise(self) -> None:
        """J = df/dX, B_q = df/dq and the output rows de/dX, de/dq at the start (central differences)."""
        from components.valve.plant_response import central_difference, state_scale

        asm, X = self.asm, self._state()
        n = len(X)
        JE = central_difference(lambda X: np.append(*self._evaluate(X)), X, 1e-4 * np.maximum(np.abs(X), state_scale(asm)))
        self._J, self._row = JE[:n], JE[n]
        q0 = asm.q

        def at_flows(q):
            asm.q = tuple(q)
            return np.append(*self._evaluate(X))

        BE = central_difference(at_flows, np.asarray(q0, float), np.full(2, 1e-4 * max(abs(q0[0]), 1e-12)))
        self._Bq, self._cq = BE[:n], BE[n]
        asm.q = q0
        self._steps = {}

    def _state(self) -> np.ndarray:
        """X now: the centre plus the deviation."""
        return self._c["X"] + self._D[:-1]

    def _recentre(self, X: np.ndarray) -> None:
        """The affine model's centre at X (the state now) under the flows commanded now."""
        self.asm.q = (float(self.q[0]), float(self.q[1]))
        f, e = self._evaluate(X)
        self._c = dict(t=self.t, X=X.copy(), q=self.q.copy(), f=f, e=e, frames={},
                       tips=[float(X[i]) for i in self._x])
        self._D = np.zeros(len(X) + 1)
        self._D[-1] = 1.0
        self.recentred += 1

    def _frame_matrix(self, dt: float) -> np.ndarray:
        """M with (X(t + dt) - X_c, e(t + dt)) = M (X(t) - X_c, 1) under the held flows q: the
        rows [Phi, Gamma_q dq + P f_c] and [c_X Phi, e_c + c_q dq + c_X (Gamma_q dq + P f_c)]
        (dq = q - q_c), one matrix-vector product per frame."""
        c = self._c
        Phi, Gq, P = self._step(dt)
        dq = self.q - c["q"]
        drive = Gq @ dq + P @ c["f"]
        n = len(drive)
        M = np.empty((n + 1, n + 1))
        M[:n, :n], M[:n, n] = Phi, drive
        M[n, :n], M[n, n] = self._row @ Phi, c["e"] + self._cq @ dq + self._row @ drive
        return M

    def _step(self, dt: float) -> tuple:
        """(Phi, Gamma_q, P) = (exp(J dt), P B_q, int_0^dt exp(J s) ds) (augmented exponential), cached."""
        from scipy.linalg import expm

        if dt not in self._steps:
            n = len(self._J)
            M = np.zeros((2 * n, 2 * n))
            M[:n, :n], M[:n, n:] = self._J * dt, np.eye(n) * dt
            E = expm(M)
            self._steps[dt] = (E[:n, :n], E[:n, n:] @ self._Bq, E[:n, n:])
        return self._steps[dt]

    @property
    def gap(self) -> float:
        """The model valves' mean gap now [m] (``start_gap`` before the first step): the plant
        gain follows it (components.control.design_plant.gain_schedule)."""
        if self._c is None:
            return self.start_gap
        tips = self._c["tips"]
        return 0.5 * sum(v._gaps(x + d)[0] for v, x, d in zip(self.asm.valves, tips, self._D[self._x].tolist()))

    def start(self) -> None:
        """The start state as the device starts (the chip at rest, both valves at rest at
        ``start_gap``, the coil currents at the bias), the Jacobian and the first centre there,
        under the flows commanded now (the first ``advance`` calls it if nobody did)."""
        from components.valve.plant_response import operating_point

        asm = self.asm
        asm.q = (float(self.q[0]), float(self.q[1]))
        X = operating_point(asm)
        X[:asm.nc] = 0.0
        for k in range(2):
            X[asm.nc + k * asm.nv + 1:asm.nc + k * asm.nv + 3] = (asm.valves[k].p.gap_open - self.start_gap, 0.0)
        self._recentre(X)
        self._linearise()
        self.value = self._c["e"]

    def advance(self, t: float) -> float:
        """Integrate the model to ``t`` under the flows commanded since the last call."""
        if self._c is None:
            self.start()
        if t > self.t:
            c, D = self._c, self._D
            if (t - c["t"] > self.RECENTRE_AGE or max(abs(D[i]) for i in self._x) > self.RECENTRE_GAP
                    or abs(math.log(max(self.value, self.E_FLOOR) / max(c["e"], self.E_FLOOR))) > self._log_ratio):
                self._recentre(self._state())
                c = self._c
            dt = round(t - self.t, 12)
            key = (dt, float(self.q[0]), float(self.q[1]))
            M = c["frames"].get(key)
            if M is None:
                M = c["frames"][key] = self._frame_matrix(dt)
            D = M @ self._D
            self.value = float(D[-1])
            D[-1] = 1.0
            self._D = D
            self.t = t
        return self.value

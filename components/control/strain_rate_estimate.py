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
* :class:`ValveChipStrainRateEstimator` (``flow_model_valve``; off in the device for now: it
  costs ~11 ms CPU per 60 fps frame as the gaps drift into new grid cells): the chip with
  both two-way membrane valves at the bias command, starting as the device does (chip at
  rest, both tips at rest at the commissioned gap ``flow_model_gap``), common mode (delta = 0), the coupling of
  components.valve.plant_response: the chamber pressure p_ch loads each tip, m dv/dt =
  K_f i + F_0 - k x - A_p p_ch (+ contact), the gap g = h0 - x sets the outlet resistance
  (R ~ 1/g^3, thesis 4.3), and the swept flow A_p dx/dt enters the chamber node.  A climb
  raises p_ch, the membranes retract along their slow mode (tau = A_p^2 R_ch / k ~ 13-25 s)
  and the swept volume delays that, but the gaps open by 3.5 um over the 500 fps envelope's
  climb (30.2 -> 33.7 um), the outlet resistance falls and the tubings discharge faster: the
  true e leads the chip-only copy by 6-9 % (scenarios/results/envelope.md, session 8, "the e
  estimate on a climb", where each part is isolated).  The coupled ODE is nonlinear (the
  gap in R, the pressure in the gap's balance), so it is linearised, dX/dt = f(X_j) +
  A_j (X - X_j) + B_j (q - q_j), about points X_j of a grid in flow (ratio 1.05) and held gap
  (0.1 um; plant_response.held_gap_point: the gaps at that value, every faster mode relaxed,
  f(X_j) the slow drift), the point chosen each step from the model's own e and gap, and
  stepped exactly over the frame by the zero-order hold of (q - q_j, 1) (augmented matrix
  exponential; models and steps cached: a climb visits a few tens of grid points).  On the
  climb it matches the integrated nonlinear forms to < 0.1 % (tests).

Assumptions and errors: the valves' differential motion (the control action) changes the
total outlet resistance only to second order (it is antisymmetric about the bias) and is
ignored; a pump's step quantisation and accuracy (+-0.35 %, thesis 4.5) and any mismatch of
the commissioned chip parameters are model error.  The estimate is checked against the
device's true strain rate in the tests (a held full-device run), never fed from it.
"""
from __future__ import annotations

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
    the bias command (the two-way valves' gaps and swept volume included), scheduled on e."""

    GRID = 1.05                               # ratio between neighbouring linearisation flows
    E_MIN = 1.0                               # [1/s] the lowest linearisation point
    GAP_STEP = 0.1e-6                         # [m] between neighbouring linearisation gaps

    def __init__(self, chip_parameters: dict, valve_parameters: dict, bias_command: float, start_gap: float):
        from components.fluidics.chip import ChipNetwork
        from components.valve.plant_response import _Assembly
        from components.valve.valves import MembraneValve

        chip = _parameters(chip_parameters, "flow_model", ChipNetwork)
        valve = _parameters(valve_parameters, "flow_model_valve", MembraneValve)
        self.asm = _Assembly(chip, valve, 0.0, 0.0, float(bias_command), True)
        self.chip = self.asm.chip
        self._k = self.chip.output_names().index("strain_rate")
        self.t = 0.0
        self.q = np.zeros(2)
        self._models: dict = {}
        self._X = None
        self.start_gap = float(start_gap)
        self.value = 0.0

    def _e(self, X: np.ndarray) -> float:
        xc, xv = self.asm.unpack(X)
        return float(self.chip.outputs(0.0, xc, self.asm.chip_inputs(xv))[self._k])

    def _model(self, key: tuple) -> dict:
        """The linearisation at grid point (j, l): q_main = E_MIN GRID^j / per_flow, both gaps
        held at l GAP_STEP, every faster mode relaxed (plant_response.held_gap_point)."""
        from components.valve.plant_response import _jacobians, _scale, held_gap_point

        if key not in self._models:
            asm, (j, l) = self.asm, key
            q0 = (self.E_MIN * self.GRID ** j / self.per_flow, 0.0)
            asm.q = q0
            X0 = held_gap_point(asm, l * self.GAP_STEP)
            f0 = asm.evaluate(X0, 0.0)[0]
            A = _jacobians(asm, X0)[0]
            n = len(X0)
            B = np.empty((n, 3))
            B[:, 2] = f0                          # the slow drift of the held gaps
            for i in range(2):
                dq = 1e-4 * q0[0]
                qp, qm = list(q0), list(q0)
                qp[i] += dq
                qm[i] -= dq
                asm.q = tuple(qp)
                fp = asm.evaluate(X0, 0.0)[0]
                asm.q = tuple(qm)
                fm = asm.evaluate(X0, 0.0)[0]
                B[:, i] = (fp - fm) / (2 * dq)
            asm.q = q0
            h = 1e-4 * np.maximum(np.abs(X0), _scale(asm))
            row = np.array([(self._e(X0 + h[i] * np.eye(n)[i]) - self._e(X0 - h[i] * np.eye(n)[i])) / (2 * h[i])
                            for i in range(n)])
            self._models[key] = dict(X0=X0, q0=np.array(q0), A=A, B=B, row=row, e0=self._e(X0), steps={})
        return self._models[key]

    def _index(self, e: float, X: np.ndarray) -> tuple:
        gaps = self.asm.chip_inputs(self.asm.unpack(X)[1])[2:4]
        return (int(round(np.log(max(e, self.E_MIN) / self.E_MIN) / np.log(self.GRID))),
                int(round(0.5 * float(gaps.sum()) / self.GAP_STEP)))

    def _step(self, m: dict, dt: float) -> tuple:
        """(Phi, Gamma) of the ZOH step dt (augmented matrix exponential), cached."""
        from scipy.linalg import expm

        if dt not in m["steps"]:
            n = len(m["X0"])
            M = np.zeros((n + 3, n + 3))
            M[:n, :n], M[:n, n:] = m["A"] * dt, m["B"] * dt
            E = expm(M)
            m["steps"][dt] = (E[:n, :n], E[:n, n:])
        return m["steps"][dt]

    def advance(self, t: float) -> float:
        """Integrate the model to ``t`` under the flows commanded since the last call."""
        from components.valve.plant_response import operating_point

        if self._X is None:     # as the device starts: the chip at rest, both valves at rest at start_gap
            asm = self.asm
            asm.q = (float(self.q[0]), float(self.q[1]))
            self._X = operating_point(asm)                        # the coil currents at the bias
            self._X[:asm.nc] = 0.0
            for k in range(2):
                self._X[asm.nc + k * asm.nv + 1:asm.nc + k * asm.nv + 3] = (asm.valves[k].p.gap_open - self.start_gap, 0.0)
            self.value = self._e(self._X)
        if t > self.t:
            m = self._model(self._index(self.value, self._X))
            Phi, Gam = self._step(m, round(t - self.t, 12))
            self._X = m["X0"] + Phi @ (self._X - m["X0"]) + Gam @ np.append(self.q - m["q0"], 1.0)
            self.t = t
            self.value = float(m["e0"] + m["row"] @ (self._X - m["X0"]))
        return self.value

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


def _chip_parameters(params: dict) -> dict:
    """The chip parameters in SI (scenario strings like '100 um' parsed with the chip's units)."""
    from components.fluidics.chip import ChipNetwork

    units = {v.name: v.unit for v in ChipNetwork.variables if v.causality.name == "PARAMETER"}
    out = {}
    for key, value in (params or {}).items():
        if key not in units:
            raise ParameterError(f"flow_model.{key}", value, "not a ChipNetwork parameter")
        if isinstance(value, str) and units[key] not in ("", "1"):
            try:
                value = parse_quantity(value, units[key])
            except UnitError as exc:
                raise ParameterError(f"flow_model.{key}", value, str(exc)) from exc
        out[key] = value
    return out


class StrainRateEstimator:
    """e_hat(t) from the commanded flows through a copy of the chip network."""

    def __init__(self, chip_parameters: dict, bias_gap: float):
        from components.fluidics.chip import ChipNetwork

        if not bias_gap > 0.0:
            raise ParameterError("flow_model_gap", bias_gap, "the valves' gap at the bias must be > 0")
        self.chip = ChipNetwork(name="flow_model", **_chip_parameters(chip_parameters))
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

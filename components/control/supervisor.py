"""Supervisor of an experiment: fill -> inject -> capture -> hold -> ramp -> done | lost.

The sequence the thesis ran by hand (5.1.5, 5.2.2, 5.3): fill the system with the main flow
and no cell; push the cell through the T-junction with the cell pump, then stop that pump;
wait for the cell to arrive near the stagnation point and engage the position control;
hold it; raise the main flow step by step (the scenario's hold levels), measuring the
Taylor deformation D averaged over the settled part of each level; finish, or report the
loss: when, at which strain rate, and why.

Fill, inject, capture and the first hold run at ``q_capture`` (a low flow: capture at
e T <~ 0.3, where one frame of latency costs little), or at the first level's flow if it
is None.  ``highest_strain_rate_held`` is the highest level (its mean strain rate over the
level) held for its whole hold time: a level on which the cell is lost does not count.

Loss reasons (:class:`components.control.tracker.LossReason`): POSITION_ERROR (the estimated
offset from the centre exceeds ``max_position_error``), VALVE_SATURATION (the differential
command stayed at its limit for ``saturation_frames`` frames while the offset grew: the
valves cannot move the stagnation point past the cell any more), MISSED_FRAMES /
COVARIANCE / FIELD_OF_VIEW (camera limits, from the tracker), NEVER_ARRIVED (capture
timed out).  A loss is a state, not an exception.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

from cosim.units import parse_quantity


class Phase(IntEnum):
    FILL = 0
    INJECT = 1
    CAPTURE = 2
    HOLD = 3
    RAMP = 4
    DONE = 5
    LOST = 6


NEVER_ARRIVED = 6     # loss reason code beyond LossReason's


def _si(v, unit: str) -> float:
    """A YAML value in SI: numbers pass through (already SI), strings are parsed."""
    if isinstance(v, (int, float)):
        return float(v)
    return parse_quantity(str(v), unit)


def parse_levels(levels) -> list[tuple[float, float]]:
    """[{q: '2 uL/min', hold: '2 s'}, ...] -> [(q_main m^3/s, hold s), ...]."""
    out = []
    for lev in levels or []:
        if isinstance(lev, dict):
            out.append((_si(lev["q"], "m^3/s"), _si(lev.get("hold", 1.0), "s")))
        else:
            out.append((_si(lev[0], "m^3/s"), _si(lev[1], "s")))
    return out


@dataclass
class SupervisorConfig:
    levels: list = field(default_factory=lambda: [(2.0e-9 / 60, 2.0)])   # (q_main, hold)
    fill_time: float = 0.5
    q_cell_inject: float = 0.6e-9 / 60         # thesis 5.2.2: 0.6 uL/min
    inject_time: float = 0.5
    capture_radius: float = 3e-6
    capture_timeout: float = 10.0
    hold_time: float = 1.0
    measure_fraction: float = 0.5              # D averaged over the last half of a level
    max_position_error: float = 20e-6
    saturation_frames: int = 10
    q_capture: float | None = None             # main flow until the ramp (None: the first level's)


class Supervisor:
    """The state machine; call :meth:`step` once per frame."""

    def __init__(self, cfg: SupervisorConfig):
        self.cfg = cfg
        self.phase = Phase.FILL
        self.t_phase = 0.0
        self.level = 0
        self.capture_time = None
        self.loss_time = None
        self.loss_strain_rate = None
        self.loss_reason = 0
        self.highest_strain_rate_held = 0.0
        self.D_sum = 0.0
        self.D_n = 0
        self.D_levels: list[tuple[float, float]] = []   # (mean strain rate, mean D)
        self._e_sum = 0.0
        self._sat_count = 0
        self._last_abs_x = None
        self.ramped = False
        self._e_level_sum = 0.0
        self._e_level_n = 0

    # ---- outputs -----------------------------------------------------------------
    @property
    def control_enabled(self) -> bool:
        return self.phase in (Phase.CAPTURE, Phase.HOLD, Phase.RAMP, Phase.DONE)

    @property
    def q_main(self) -> float:
        lv = self.cfg.levels
        if self.phase in (Phase.RAMP, Phase.DONE, Phase.LOST) and (lv and self.ramped):
            return lv[min(self.level, len(lv) - 1)][0]
        return lv[0][0] if self.cfg.q_capture is None else self.cfg.q_capture

    @property
    def q_cell(self) -> float:
        return self.cfg.q_cell_inject if self.phase == Phase.INJECT else 0.0

    @property
    def release(self) -> float:
        return 0.0 if self.phase == Phase.FILL else 1.0

    def _enter(self, phase, t):
        self.phase, self.t_phase = phase, t

    def _lose(self, t, e, reason):
        self.loss_time, self.loss_strain_rate, self.loss_reason = t, e, int(reason)
        self._enter(Phase.LOST, t)

    # ---- one frame -----------------------------------------------------------------
    def step(self, t, *, tracker, strain_rate, D_meas=None, saturated=False, found=False):
        from components.control.tracker import LossReason
        c = self.cfg
        ph = self.phase
        if ph in (Phase.DONE, Phase.LOST):
            if ph == Phase.DONE and tracker.lost:
                self._lose(t, strain_rate, tracker.reason)
            return
        if ph == Phase.FILL:
            if t - self.t_phase >= c.fill_time:
                self._enter(Phase.INJECT, t)
            return
        if ph == Phase.INJECT:
            if t - self.t_phase >= c.inject_time or tracker.confirmed:
                self._enter(Phase.CAPTURE, t)
            return
        # from here the cell should be, or be coming, in view
        if tracker.lost:
            self._lose(t, strain_rate, tracker.reason)
            return
        if ph == Phase.CAPTURE:
            if not tracker.active:
                if t - self.t_phase > c.capture_timeout:
                    self._lose(t, strain_rate, NEVER_ARRIVED)
                return
            x, y = tracker.position
            ys = tracker.ky.estimate(1)
            if tracker.confirmed and abs(x) < c.capture_radius and abs(y - ys) < c.capture_radius:
                self.capture_time = t
                self._enter(Phase.HOLD, t)
            elif t - self.t_phase > c.capture_timeout:
                self._lose(t, strain_rate, NEVER_ARRIVED)
            return
        # HOLD / RAMP: watch the loss conditions
        x, _ = tracker.position
        ax = abs(x)
        if ax > c.max_position_error:
            self._lose(t, strain_rate, LossReason.POSITION_ERROR)
            return
        growing = self._last_abs_x is not None and ax > self._last_abs_x
        self._sat_count = self._sat_count + 1 if (saturated and growing) else 0
        self._last_abs_x = ax
        if self._sat_count >= c.saturation_frames:
            self._lose(t, strain_rate, LossReason.VALVE_SATURATION)
            return
        if ph == Phase.HOLD:
            if t - self.t_phase >= c.hold_time:
                self.level = 0
                self.ramped = True
                self._enter(Phase.RAMP, t)
            return
        # RAMP
        hold = c.levels[self.level][1]
        self._e_level_sum += strain_rate
        self._e_level_n += 1
        if t - self.t_phase >= (1.0 - c.measure_fraction) * hold and D_meas is not None \
                and D_meas == D_meas:
            self.D_sum += D_meas
            self._e_sum += strain_rate
            self.D_n += 1
        if t - self.t_phase >= hold:
            self.highest_strain_rate_held = max(self.highest_strain_rate_held,
                                                self._e_level_sum / max(self._e_level_n, 1))
            self._e_level_sum, self._e_level_n = 0.0, 0
            if self.D_n:
                self.D_levels.append((self._e_sum / self.D_n, self.D_sum / self.D_n))
            self.D_sum = self._e_sum = 0.0
            self.D_n = 0
            if self.level + 1 < len(c.levels):
                self.level += 1
                self._enter(Phase.RAMP, t)
            else:
                self._enter(Phase.DONE, t)

    @property
    def D_level_mean(self) -> float:
        return self.D_sum / self.D_n if self.D_n else float("nan")

"""Error-controlled variable-step master with rollback (step doubling).

From a snapshot at t, the system takes one step H and, after rollback, two steps H/2 with
the same base scheme (Jacobi or Gauss-Seidel).  The difference, divided by 2^p - 1,
estimates the local error of the two-half-step result (Richardson; Hairer, Nørsett &
Wanner, "Solving ODEs I", sec. II.4).  Applied to co-simulation communication steps by
Arnold, Clauss & Schierz (2013).  p = 1 for hold, 2 for linear extrapolation.

What is controlled: with ``control: global`` every continuous real output of every
component, connected or not, so a component at the end of a chain is error controlled as
well as one inside a loop (FMU states are not visible, outputs are, so native and FMU runs
control the same quantities); with ``control: local`` the connected ones only (the former
behaviour: all outputs made the whole-device test 7x slower under Jacobi).
Scale of output i: atol + rtol * max(nominal_i, max |y_i| so far), nominal_i the output's
declared ``nominal`` (FMI; e.g. 10 Pa for a chip pressure): an output that starts from 0 at
rest is controlled against its physical scale, not relatively (with only atol = 1e-12 SI the
bench of pumps, chip and valves stopped at t = 1e-7 s, BENCHMARKS.md).  The norm is the
largest ratio over the outputs (the benchmarks' error is the largest over the signals).

``control: local`` (default) holds each step's local error below the tolerance, next step
H * clip(0.9 norm^(-1/(p+1)), 0.2, 4); the global error is then a multiple of the tolerance
(x21 .. x80 on the oscillator at 1e-2 .. 1e-4, linear extrapolation).  ``control: global`` holds it below (H / T) times
the tolerance, T the run's duration (error per unit step; Hairer et al. II.4), so the
local errors add up to at most the tolerance where the dynamics do not amplify them; the
accepted error per unit step is ~ H^p, next step H * clip(0.9 norm^(-1/p), 0.2, 4).  It
costs steps ~ T (C T / tol)^(1/p): measured in BENCHMARKS.md.  Two kinds of output error
do not add up over steps and are held below the tolerance itself (no share H / T):

* outputs with direct feedthrough (``depends_on``): their part from the inputs is an
  algebraic error of the step's input (a chip pressure from a valve's swept flow), O(H)
  however small H, not a local error that accumulates (their states are controlled through
  the state-only outputs, e.g. the chip's stored volume);
* outputs declared ``mean_over_step`` (a pump's delivered flow, a valve's swept flow: the
  mean over the last step, not a point value): controlled through their integral over the
  step, H y_full against H (y_first + y_second) / 2 of the two half steps, on the
  integral's scale nominal * T with the share H / T, i.e. |y_full - mean of the halves| <=
  tol * nominal (compared as point values, one step and the last half step differ by
  slope * H / 4 whatever H: ratio ~10 at every H on the bench).

With the Gauss-Seidel base the source of a step-mean output steps before its consumers in a
loop (``step_mean_first``: the chip integrates the valves' swept flow over the step it
takes, not the one before, which is a lag of one step that no step size made small: ratio
1.9 at every H from 1e-4 to 1e-8 s on the bench, shown in BENCHMARKS.md).

A step at ``min_step`` that still misses the per-unit-step bound is accepted if it meets the
per-step bound (the tolerance itself): a discontinuity of the right-hand side inside a step
(a valve reaching its leak gap) gives a local error O(H), which the per-unit-step bound
rejects at every H, while one such step adds at most the tolerance.  ``stats.extra
['floor_steps']`` counts them.  When a step at ``min_step`` (or with t + H == t) misses the
per-step bound too, the run stops naming the component and variable with the largest error;
so does a run past ``max_steps`` steps (accepted + rejected).  After a rejection the next
step does not grow, and a second rejection in a row at least halves H (Hairer et al. II.4;
on the bench 30 % fewer trial steps: 304 + 333 against 206 + 691 at 1e-2 over 50 ms).

Coupling outputs declared with discrete variability (phase codes, counters, flags: an
integer or boolean output, or a real one declared ``Variability.DISCRETE``) are left out of
the norm: they are piecewise constant, a difference of two step-doubling results is a
jump, not a local error, and no step size makes it small.

Events.  At t0 and at every component's ``next_event_time`` t_e the master takes an *event
step* without error control (the equivalent of FMI event mode: the discrete outputs are
updated and propagated) over [t_e - d, t_e + d], d = ``event_step`` (default
max(min_step, 1e-9 s)); the error-controlled step before it ends at t_e - d.  A sampled
component (the controller) changes its outputs at t_e, and a component that steps before it
(or any component under Jacobi) would see the new value only at the end of the step; a
profile breakpoint's new value is the output at t_e, which a Gauss-Seidel step ending at t_e
would hand to its consumers over the whole step.  Either way the one step H and the two
steps H/2 would see the change at different times, and the error estimate would be O(1)
for every H (1e4 on a 10 mV step into a 2 ms lag).  Straddling t_e, both estimates of the
steps around it see the same values.  The extrapolation history is cleared across the event.
"""
from __future__ import annotations

import numpy as np

from ..component import ComponentError, StepDiscarded
from ..variables import Variability
from .base import Master
from .gauss_seidel import GaussSeidelMaster, step_mean_first
from .jacobi import JacobiMaster


class AdaptiveMaster(Master):
    name = "adaptive"
    needs_rollback = True

    def __init__(self, system, step, extrapolation=0, tolerance=1e-4, atol=1e-12, control="local",
                 min_step=1e-9, max_step=None, base="jacobi", event_step=None, max_steps=10_000_000):
        super().__init__(system, step, extrapolation)
        if base not in ("jacobi", "gauss_seidel"):
            raise ValueError(f"adaptive base must be one of ['gauss_seidel', 'jacobi'], got {base!r}")
        self.base = JacobiMaster(system, step, extrapolation) if base == "jacobi" else \
            GaussSeidelMaster(system, step, extrapolation, order=step_mean_first(system))
        self.base.stats = self.stats
        self.rtol, self.atol = float(tolerance), float(atol)
        self.min_step, self.max_step = float(min_step), float(max_step or np.inf)
        self.order = 1 + extrapolation
        self.max_steps = int(max_steps)
        self.event_step = float(event_step) if event_step else max(self.min_step, 1e-9)
        if control not in ("local", "global"):
            raise ValueError(f"adaptive control must be 'local' or 'global', got {control!r}")
        connected = set(system.coupling_refs)
        chosen = [(n, v) for n, c in system.components.items() for v in c.output_variables()
                  if v.type == "real" and v.variability != Variability.DISCRETE
                  and (control == "global" or (n, v.name) in connected)]
        self.coupled = [(n, v.name) for n, v in chosen]
        self._where = [(system.components[n], system.components[n].output_names().index(v)) for n, v in self.coupled]
        self._declared = np.array([v.nominal or 0.0 for _, v in chosen])
        self._mean = np.array([v.mean_over_step for _, v in chosen], bool)
        self._feedthrough = np.array([v.depends_on != () for _, v in chosen], bool)
        self.control = control
        self.horizon = None
        self._event = None
        self._nominal = None
        self.error_norms: list[float] = []

    def run(self, t_end, t0=0.0, on_step=None, record=None):
        self.horizon = t_end - t0
        return super().run(t_end, t0, on_step, record)

    def controlled_values(self) -> np.ndarray:
        """The controlled outputs (module docstring)."""
        return np.fromiter((c.y[i] for c, i in self._where), float, len(self._where))

    def initialize(self, t0=0.0):
        super().initialize(t0)
        self.base.initialize(t0)
        self._nominal = np.maximum(self._declared, np.abs(self.controlled_values()))
        self._event = (t0, t0 + self.event_step)     # every sampled component samples at t0

    def propose(self, t, t_end):
        h = min(self.h, self.max_step, t_end - t)
        if self._at_event(t):
            return min(self._event[1] - t, t_end - t)      # the event step comes first (_advance)
        self._event = None
        te = min((e for e in (c.next_event_time(t) for c in self.system.components.values())
                  if e is not None and t < e), default=np.inf)
        d = self.event_step
        if te > t + h + d:
            return h
        if te - t > 2 * d:         # an error-controlled step to te - d, then the event step over te
            self._event = (te - d, te + d)
            return te - d - t
        self._event = (t, te + d)  # already within d of te: this step is the event step
        return min(te + d - t, t_end - t)

    def _at_event(self, t):
        return self._event is not None and abs(t - self._event[0]) <= 1e-12 * max(1.0, abs(t))

    def _event_step(self, t, h):
        """Take the event step from ``t`` over an event instant (module docstring)."""
        self._event = None
        self.base._advance(t, h)
        self.base._history.clear()
        self._history.clear()
        self._nominal = np.maximum(self._nominal, np.abs(self.controlled_values()))
        return h

    def _error_ratio(self, y_full, y_first, y_half, h):
        """Per controlled output: estimated error / allowed error (module docstring)."""
        self._nominal = np.maximum(self._nominal, np.abs(y_half))
        scale = self.atol + self.rtol * self._nominal
        share = h / self.horizon if self.control == "global" and self.horizon else 1.0
        diff = np.abs(y_full - y_half) / (scale * np.where(self._feedthrough, 1.0, share))
        mean = np.abs(y_full - 0.5 * (y_first + y_half)) / scale
        return np.where(self._mean, mean, diff) / (2 ** self.order - 1)

    def _local_norm(self, ratio, h):
        """The error norm against the per-step bound (the tolerance itself, no share h / T)."""
        if self.control != "global" or not self.horizon:
            return float(np.max(ratio)) if len(ratio) else 0.0
        per_step = np.where(self._feedthrough | self._mean, 1.0, h / self.horizon)
        return float(np.max(ratio * per_step)) if len(ratio) else 0.0

    def _after_discard(self, exc, snapshot, t, h):
        """Roll back a discarded step; retry up to where the component got, else half as long."""
        self.base.set_state(snapshot)
        self.stats.rejected_steps += 1
        self.stats.rollbacks += 1
        reached = exc.last_successful_time
        h_new = reached - t if reached is not None and t < reached < t + h / 2 else h / 2
        if h_new < self.min_step:
            raise ComponentError(exc.component, f"adaptive master: steps from t = {t:.6g} s keep being "
                                 f"discarded down to {self.min_step:g} s") from None
        return h_new

    def _advance(self, t, h):
        base = self.base
        if self._at_event(t):
            return self._event_step(t, h)
        if self.stats.steps + self.stats.rejected_steps >= self.max_steps:
            raise ComponentError(self.coupled[0][0] if self.coupled else "adaptive",
                                 f"adaptive master exceeded max_steps = {self.max_steps} at t = {t:.6g} s")
        grow = 4.0
        while True:
            snapshot = base.get_state()
            try:
                base._advance(t, h)
                y_full = self.controlled_values()
                base.set_state(snapshot)
                base._advance(t, h / 2)
                y_first = self.controlled_values()
                base._advance(t + h / 2, h / 2)
            except StepDiscarded as exc:
                h = self._after_discard(exc, snapshot, t, h)
                continue
            y_half = self.controlled_values()
            ratio = self._error_ratio(y_full, y_first, y_half, h)
            norm = float(np.max(ratio)) if len(ratio) else 0.0
            p = self.order if self.control == "global" else self.order + 1
            factor = 0.9 * norm ** (-1.0 / p) if norm > 0 else 4.0
            at_floor = h <= self.min_step * (1.0 + 1e-9) or not t + 0.2 * h > t
            if norm <= 1.0 or (at_floor and self._local_norm(ratio, h) <= 1.0):
                self.error_norms.append(norm)
                self.stats.extra["floor_steps"] = self.stats.extra.get("floor_steps", 0) + (norm > 1.0)
                self.h = h * min(grow, max(0.2, factor))
                return h
            base.set_state(snapshot)
            self.stats.rejected_steps += 1
            self.stats.rollbacks += 1
            if at_floor:
                worst = int(np.argmax(ratio))
                comp, var = self.coupled[worst]
                raise ComponentError(comp, f"adaptive master cannot meet tolerance {self.rtol:g} at "
                                     f"t = {t:.6g} s with steps above {self.min_step:g} s "
                                     f"(error ratio {ratio[worst]:.3g})", var)
            h = max(h * min(0.9 if grow > 1.0 else 0.5, max(0.2, factor)), self.min_step)
            grow = 1.0    # no growth right after a rejection; a second one in a row at least halves H

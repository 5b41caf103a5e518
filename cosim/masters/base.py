"""The master template: bookkeeping in ``run``/``advance``, one hook per algorithm.

Like scipy's ``OdeSolver``, the public ``advance(t, h)`` keeps the statistics and checks
the result; a subclass implements ``_advance(t, h) -> h_taken``.  Input extrapolation
(order 0: hold; order 1: linear from the last two communication points) is shared here.
After every step ``advance`` checks every output for NaN / inf and the coupling outputs for the
growing period-2 oscillation of an unstable coupling (``OscillationWatch``), both in one C call
(cosim.masters.event_checks; the Python pair without a C compiler).  The output vector they checked
is ``Master.checked_outputs`` while ``on_step`` runs, and ``run``'s ``record(t, outputs)`` is handed it
directly at every communication point (the run's recorder: its row without gathering every output
again, and without a closure between the master and the recorder).
"""
from __future__ import annotations

import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from ..component import ComponentError, SimulationTerminated, Status, StepDiscarded
from ..system import System
from .event_checks import EventChecks


@dataclass
class MasterStats:
    steps: int = 0
    rejected_steps: int = 0
    rollbacks: int = 0
    component_steps: dict = field(default_factory=dict)
    wall_time_s: float = 0.0
    cpu_time_s: float = 0.0   # process CPU time of the run (a shared machine's wall time includes waiting)
    terminated: str = ""   # who ended the run early and why (FMI terminate), else empty
    extra: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"steps": self.steps, "rejected_steps": self.rejected_steps,
                "rollbacks": self.rollbacks, "component_steps": dict(self.component_steps),
                "wall_time_s": self.wall_time_s, "cpu_time_s": self.cpu_time_s, "terminated": self.terminated, **self.extra}


class OscillationWatch:
    """Detects the numerical instability of a fixed-step coupling before it overflows.

    An unstable explicit coupling has an amplification factor below -1: a coupling output
    then flips the sign of its increment at every macro step while the increment grows
    (a period-2h oscillation; Kübler & Schiehlen 2000, Busch 2016 on zero-stability of
    co-simulation).  A physical signal does not do that for ``window`` steps in a row with
    a total growth above ``growth``.  When one does, the run stops naming the output.
    """

    def __init__(self, system: System, window: int = 25, growth: float = 1e3):
        self.system, self.window, self.growth = system, window, growth
        self.refs = system.coupling_refs
        self.reset()

    def reset(self) -> None:
        n = len(self.refs)
        self._last = None
        self._diff = np.zeros(n)
        self._abs_diff, self._neg_sign = np.zeros(n), np.zeros(n)
        self._count = np.zeros(n, dtype=int)
        self._start = np.zeros(n)
        self._counting = False      # some count is nonzero

    def check(self, t: float, outputs: np.ndarray | None = None) -> None:
        """One macro step's check; ``outputs``: ``system.output_vector()`` if already taken."""
        if not self.refs:
            return
        y = self.system.coupling_values() if outputs is None else outputs[self.system._coupling_index]
        if self._last is not None:
            d = y - self._last
            # a flip: the increment changes sign and grows, -sign(d_prev) d > |d_prev| (the same
            # set as sign(d) == -sign(d_prev) and |d| > |d_prev|, in one product: 0 or NaN is no flip)
            flips = self._neg_sign * d > self._abs_diff
            if flips.any():
                self._start = np.where(flips & (self._count == 0), np.abs(self._diff), self._start)
                self._count = np.where(flips, self._count + 1, 0)
                bad = (self._count >= self.window) & (np.abs(d) > self.growth * self._start)
                if bad.any():
                    k = int(np.argmax(bad))
                    raise self.error(t, k, int(self._count[k]), float(d[k]), float(self._start[k]))
            elif self._counting:
                self._count[:] = 0
            self._counting = bool(flips.any())
            self._diff, self._abs_diff = d, np.abs(d)
            self._neg_sign = np.sign(d)
            np.negative(self._neg_sign, out=self._neg_sign)
        self._last = y

    def error(self, t: float, k: int, count: int, d: float, start: float) -> ComponentError:
        """The error that stops the run: coupling output k oscillates (``count`` flips in a row,
        its last increment d against the amplitude ``start`` at the first flip)."""
        comp, var = self.refs[k]
        return ComponentError(comp, f"numerical instability at t = {t:.6g} s: the output oscillates "
                              f"with growing amplitude at every macro step ({count} steps, "
                              f"x{abs(d) / max(start, 1e-300):.3g}); reduce the step or "
                              "use a master that iterates the coupling", var)


class Master(ABC):
    """Base class of co-simulation masters.

    ``step`` is the macro (communication) step; ``extrapolation`` the order (0 or 1) of
    the input extrapolation handed to components as input derivatives.
    """

    name = "master"
    needs_rollback = False

    def __init__(self, system: System, step: float, extrapolation: int = 0):
        if step <= 0:
            raise ValueError(f"master step must be positive, got {step}")
        if extrapolation not in (0, 1):
            raise ValueError(f"extrapolation order must be 0 or 1, got {extrapolation}")
        self.system, self.h, self.extrapolation = system, float(step), extrapolation
        self.stats = MasterStats(component_steps={n: 0 for n in system.components})
        self._history: dict[str, tuple[float, np.ndarray]] = {}
        self._watch = OscillationWatch(system)
        self._checks = EventChecks(system, self._watch)
        # every output at the communication point that ``on_step`` is called at, as the checks took it
        # (``System.output_vector``'s buffer); None before the first step (nothing checked yet)
        self.checked_outputs = None
        self._record = None     # ``run``'s record(t, outputs), or None
        if self.needs_rollback:
            system.check_rollback(self.name)

    # ---- template -------------------------------------------------------------------
    def initialize(self, t0: float = 0.0) -> None:
        for comp in self.system.components.values():
            comp.t = t0
        self.system.propagate()
        self._history.clear()
        self._checks.reset()

    def advance(self, t: float, h: float) -> float:
        """Advance the whole system from ``t`` by at most ``h``; return the step taken."""
        taken = self._advance(t, h)
        self.stats.steps += 1
        self.checked_outputs = self.system.output_vector()
        self._checks(t + taken, self.checked_outputs)   # the finite check and the oscillation watch
        return taken

    @abstractmethod
    def _advance(self, t: float, h: float) -> float:
        """Advance every component from ``t``; return the step actually taken."""

    def propose(self, t: float, t_end: float) -> float:
        return min(self.h, t_end - t)

    def run(self, t_end: float, t0: float = 0.0, on_step=None, record=None) -> MasterStats:
        """Simulate to ``t_end``; after every communication point t, ``record(t, outputs)`` with
        ``outputs`` the output vector the checks took at t (``checked_outputs``; None at t0, where
        nothing was checked), then ``on_step(t)``.

        A component that ends the simulation (:class:`SimulationTerminated`) ends the run at
        the last communication point it completed; ``stats.terminated`` says who and why.
        """
        start, cpu = time.perf_counter(), time.process_time()
        self.initialize(t0)
        self.checked_outputs = None
        self._record = record
        t = t0
        if record is not None:
            record(t, None)
        if on_step:
            on_step(t)
        eps = 1e-12 * max(1.0, abs(t_end))
        try:
            while t < t_end - eps:
                t = self._run_step(t, t_end, on_step)
        except SimulationTerminated as exc:
            self.stats.terminated = str(exc)
        finally:
            self.stats.wall_time_s += time.perf_counter() - start
            self.stats.cpu_time_s += time.process_time() - cpu
        return self.stats

    def _run_step(self, t: float, t_end: float, on_step) -> float:
        """One communication point of ``run``: the step ``propose`` gives, ``record`` and ``on_step``
        after it; returns the time reached.  A master that takes several points in one call (the
        hybrid master's block events in C) calls them at each of them."""
        t += self.advance(t, self.propose(t, t_end))
        if self._record is not None:
            self._record(t, self.checked_outputs)
        if on_step:
            on_step(t)
        return t

    # ---- shared pieces ----------------------------------------------------------------
    def step_component(self, name: str, t: float, h: float) -> None:
        status = self.system.components[name].do_step(t, h)
        self.stats.component_steps[name] += 1
        if status == Status.DISCARD:
            raise StepDiscarded(name, f"do_step({t:.6g}, {h:.3g}) was discarded; the {self.name} master cannot "
                                "retry a discarded step (use master.type: adaptive)",
                                getattr(self.system.components[name], "last_successful_time", None))
        if status > Status.WARNING:
            raise ComponentError(name, f"do_step({t:.6g}, {h:.3g}) returned {status.name}")

    def input_derivative(self, name: str, t: float, u: np.ndarray) -> np.ndarray | None:
        """Order-1 extrapolation slope from the last communication point; records ``u``."""
        previous = self._history.get(name)
        self._history[name] = (t, u)
        if self.extrapolation == 0 or previous is None or t <= previous[0]:
            return None
        return (u - previous[1]) / (t - previous[0])

    def set_inputs(self, name: str, t: float) -> None:
        u = self.system.gather_inputs(name)
        self.system.components[name].set_input_vector(u, self.input_derivative(name, t, u))

    def get_state(self):
        return self.system.get_state(), dict(self._history)

    def set_state(self, state) -> None:
        self.system.set_state(state[0])
        self._history = dict(state[1])

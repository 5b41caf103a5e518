"""The component contract, with FMI 2.0 co-simulation semantics.

A component declares its variables once (class attribute ``variables``) and advances with
``do_step(t, dt)`` exactly like ``fmi2DoStep``: inputs are those last set (values at ``t``
and optionally their time derivatives, as ``fmi2SetRealInputDerivatives``), and afterwards
the outputs are those at ``t + dt``.  Outputs that depend directly on inputs
(``depends_on``) are recomputed when inputs are set, as FMI requires.

A subclass implements:

* ``setup()`` (optional): derived quantities and the initial state, after parameters are set;
  raise :class:`ParameterError` for a physically invalid combination.
* ``_do_step(t, dt)``: advance the internal state; return ``Status`` (``None`` means OK).
* ``_update_outputs()``: write ``self.y`` from the state and ``self.u`` (at time ``self.t``).

Continuous components derive from :class:`ContinuousComponent` and implement
``derivatives(t, x, u)`` and ``outputs(t, x, u)``; the monolithic and hybrid masters
integrate these together (model-exchange view, FMI 2 ME).  Optional, for those masters:

* ``jacobian(t, x, u) -> (A, B, C, D)`` with A = df/dx, B = df/du, C = dg/dx, D = dg/du
  (dense arrays); the default ``None`` means "not available": the master then uses colored
  finite differences on the sparsity known from the connection graph.
* ``event_indicators(t, x, u) -> z`` (state events, fmi2GetEventIndicators): the master
  locates every sign change of z by root finding on its dense output and then calls
  ``state_event(t, x, u, which) -> x_new`` (the re-initialisation, e.g. a contact).
* ``next_event_time(t)`` (time events: sample instants, profile breakpoints): the solver
  stops there, so a discontinuity of f is never stepped over; ``time_event(t, x, u) -> x_new``
  re-sets a discrete part of the state that changes at such an instant (a stepper's count).
  The hybrid master also calls it at every event at which the block's inputs from outside
  changed (fmi2NewDiscreteStates after inputs set in event mode: the transport's release), so
  it must re-set only what is due at t.
* ``discrete_state()``: the modes (values constant between events) a CasADi form reads as its
  fourth argument; a state or time event may change them (the transport's phase).
* ``held_inputs() -> {input name: T}`` (a DAC's zero-order hold, FMI 3 clocked inputs): the
  component takes that input only at the instants k T and holds it in between; the hybrid
  master feeds its continuous form the value latched at the last k T.

Discrete-time components derive from :class:`DiscreteComponent` and implement
``sample(t_k)``; event-driven masters step them only at their own event instants
(``next_event_time``), from t_k to the next one.  ``idle_if_inputs_unchanged = True`` tells
such a master that a sample whose inputs equal the previous sample's changes nothing (a hold,
a quantiser), so it may skip it.  ``reads_at_samples = True`` declares that the sample instants
only read the inputs (a camera's exposure: the frame is delivered later): no output changes there,
the outputs change only at ``output_event_time``.  The hybrid master then steps such a component at
its sample instant with the inputs there taken from the solver's dense output of the step that
covers the instant, without an event of its own (the step is not cut there); the other masters
step it at its ``next_event_time`` as any component.  ``get_state``/``set_state`` snapshot everything for
rollback; a component that cannot restore itself sets ``can_rollback = False``.
"""
from __future__ import annotations

import copy
import functools
import math
from abc import ABC, abstractmethod
from enum import IntEnum
from types import SimpleNamespace
from typing import ClassVar, Mapping

import numpy as np
from scipy.integrate import solve_ivp

from .variables import Causality, Variable


class Status(IntEnum):
    """fmi2Status, reduced to what a master acts on."""

    OK = 0
    WARNING = 1
    DISCARD = 2
    ERROR = 3


class ParameterError(ValueError):
    """An invalid parameter; ``key`` names it so the scenario loader can report its path."""

    def __init__(self, key: str, value, message: str):
        super().__init__(message)
        self.key, self.value, self.message = key, value, message


class ComponentError(RuntimeError):
    """A failure inside a component, naming the component and, if known, the variable."""

    def __init__(self, component: str, message: str, variable: str | None = None):
        where = f"{component}.{variable}" if variable else component
        super().__init__(f"{where}: {message}")
        self.component, self.variable = component, variable


class StepDiscarded(ComponentError):
    """A component rejected a step (fmi2Discard); ``last_successful_time`` if it said where it got."""

    def __init__(self, component: str, message: str, last_successful_time: float | None = None):
        super().__init__(component, message)
        self.last_successful_time = last_successful_time


class SimulationTerminated(ComponentError):
    """A component ended the simulation (fmi2Terminated, FMI 3 terminateSimulation) at ``time``."""

    def __init__(self, component: str, time: float, reason: str):
        super().__init__(component, reason)
        self.time, self.reason = time, reason


def _names(variables, causality):
    return tuple(v.name for v in variables if v.causality == causality)


class Component(ABC):
    """Base class of every co-simulation component (see the module docstring)."""

    variables: ClassVar[tuple[Variable, ...]] = ()
    can_rollback: ClassVar[bool] = True
    #: attributes that are caches, not state: left out of ``get_state`` snapshots
    not_state: ClassVar[tuple[str, ...]] = ()
    sample_period: float | None = None
    #: the sample instants only read the inputs, no output changes there (module docstring)
    reads_at_samples: ClassVar[bool] = False
    #: sample instants at k sample_period + sample_offset (e.g. a camera's exposure midpoint)
    sample_offset: float = 0.0

    def __init__(self, name: str = "component", **parameters):
        self.name = name
        cls = type(self)
        known = {v.name: v for v in cls.variables if v.causality == Causality.PARAMETER}
        values = {k: v.start for k, v in known.items()}
        for key, value in parameters.items():
            if key not in known:
                raise ParameterError(key, value, f"unknown parameter of {cls.__name__}")
            var = known[key]
            if var.type == "real":
                value = float(value)
                if not math.isfinite(value):
                    raise ParameterError(key, value, "must be finite")
            why = var.bound_violation(value) if var.type in ("real", "integer") else None
            if why:
                raise ParameterError(key, value, why)
            values[key] = value
        self.p = SimpleNamespace(**values)
        self.u = np.array([v.start for v in self.input_variables()], dtype=float)
        self.du = np.zeros_like(self.u)
        self.y = np.array([v.start for v in self.output_variables()], dtype=float)
        self.t = 0.0
        self._feedthrough = any(v.depends_on != () for v in self.output_variables())
        self.setup()
        self._update_outputs()

    # ---- declarations -------------------------------------------------------------
    @classmethod
    @functools.cache
    def input_variables(cls) -> tuple[Variable, ...]:
        return tuple(v for v in cls.variables if v.causality == Causality.INPUT)

    @classmethod
    @functools.cache
    def output_variables(cls) -> tuple[Variable, ...]:
        return tuple(v for v in cls.variables if v.causality == Causality.OUTPUT)

    @classmethod
    @functools.cache
    def input_names(cls) -> tuple[str, ...]:
        return _names(cls.variables, Causality.INPUT)

    @classmethod
    @functools.cache
    def output_names(cls) -> tuple[str, ...]:
        return _names(cls.variables, Causality.OUTPUT)

    @classmethod
    def variable(cls, name: str) -> Variable:
        for v in cls.variables:
            if v.name == name:
                return v
        raise KeyError(f"{cls.__name__} has no variable '{name}'")

    @classmethod
    def feedthrough(cls) -> dict[str, tuple[str, ...]]:
        """Output -> inputs it depends on directly (FMI ModelStructure)."""
        inputs = cls.input_names()
        return {v.name: (inputs if v.depends_on is None else v.depends_on)
                for v in cls.output_variables()}

    # ---- hooks ----------------------------------------------------------------------
    def setup(self) -> None:
        """Derived quantities and initial state; called once parameters are set."""

    @abstractmethod
    def _do_step(self, t: float, dt: float) -> Status | None:
        """Advance the internal state from ``t`` to ``t + dt``."""

    def _update_outputs(self) -> None:
        """Write ``self.y`` from the state and ``self.u``."""

    # ---- the step interface -----------------------------------------------------------
    def set_inputs(self, values: Mapping[str, float], derivatives: Mapping[str, float] | None = None):
        """Set inputs by name (fmi2SetReal, fmi2SetRealInputDerivatives)."""
        names = self.input_names()
        u, du = self.u.copy(), self.du.copy()
        for k, v in values.items():
            u[names.index(k)] = v
        for k, v in (derivatives or {}).items():
            du[names.index(k)] = v
        self.set_input_vector(u, du)

    def set_input_vector(self, u: np.ndarray, du: np.ndarray | None = None) -> None:
        self.u[:] = u
        if du is None:
            self.du[:] = 0.0
        else:
            self.du[:] = du
        if self._feedthrough:
            self._update_outputs()

    def input_at(self, s: float) -> np.ndarray:
        """Inputs extrapolated a time ``s`` past the step's start (order 0 or 1)."""
        return self.u + self.du * s

    def do_step(self, t: float, dt: float) -> Status:
        """Advance from ``t`` to ``t + dt`` (fmi2DoStep); outputs are then at ``t + dt``."""
        status = self._do_step(t, dt)
        if status is None:
            status = Status.OK
        elif status.__class__ is not Status:     # an int: as fmi2Status
            status = Status(status)
        if status <= Status.WARNING:
            self.t = t + dt
            self.u = self.u + self.du * dt
            self._update_outputs()
        return status

    def get_outputs(self) -> dict[str, float]:
        return dict(zip(self.output_names(), self.y.tolist()))

    def get_output(self, name: str) -> float:
        return float(self.y[self.output_names().index(name)])

    def next_event_time(self, t: float) -> float | None:
        """The next scheduled event strictly after ``t`` (sample instants by default).  A schedule:
        for every t' between t and the answer it gives the same answer until the component is
        stepped or its state set (the hybrid master keeps it in a table until then)."""
        return self.next_sample_time(t)

    def next_sample_time(self, t: float) -> float | None:
        """The first sample instant k sample_period + sample_offset after ``t`` (to 1e-9 of a
        period: an instant within that of t counts as passed); None without a sample period.  The
        instants ``DiscreteComponent._do_step`` processes: not to be overridden (the hybrid master's
        compiled loop computes a reader's next instant with these operations)."""
        if not self.sample_period:
            return None
        T, h = self.sample_period, self.sample_offset
        k = math.floor((t - h) / T + 1e-9) + 1
        return k * T + h

    def output_event_time(self, t: float) -> float | None:
        """The next instant strictly after ``t`` at which the outputs may change, a schedule as
        ``next_event_time``: its events without the sample instants for a component that
        ``reads_at_samples`` (which overrides this), else ``next_event_time``."""
        return self.next_event_time(t)

    # ---- rollback -------------------------------------------------------------------
    def get_state(self):
        """A snapshot of everything that evolves (fmi2GetFMUstate)."""
        skip = ("p",) + self.not_state
        return copy.deepcopy({k: v for k, v in self.__dict__.items() if k not in skip})

    def set_state(self, state) -> None:
        """Restore a snapshot taken by :meth:`get_state` (fmi2SetFMUstate)."""
        self.__dict__.update(copy.deepcopy(state))

    def __repr__(self):
        return f"<{type(self).__name__} {self.name!r} t={self.t:g}>"


class ContinuousComponent(Component):
    """A component given by dx/dt = f(t, x, u), y = g(t, x, u).

    ``states`` names the entries of ``self.x``.  The default ``_do_step`` integrates with
    scipy's Radau (L-stable, order 5) holding or extrapolating the inputs; components with
    a linear or otherwise exactly solvable core override it.
    """

    states: ClassVar[tuple[str, ...]] = ()
    rtol: float = 1e-8
    atol: float = 1e-12

    def setup(self) -> None:
        self.x = self.initial_state()

    def initial_state(self) -> np.ndarray:
        return np.zeros(len(self.states))

    @abstractmethod
    def derivatives(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """dx/dt."""

    @abstractmethod
    def outputs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """y, in the order of ``output_names()``."""

    def _do_step(self, t, dt):
        if len(self.x) == 0 or dt == 0.0:
            return Status.OK
        u0, du = self.u.copy(), self.du.copy()
        sol = solve_ivp(lambda s, x: self.derivatives(s, x, u0 + du * (s - t)), (t, t + dt),
                        self.x, method="Radau", rtol=self.rtol, atol=self.atol)
        if not sol.success or not np.all(np.isfinite(sol.y[:, -1])):
            return Status.DISCARD
        self.x = sol.y[:, -1]
        return Status.OK

    def _update_outputs(self):
        self.y[:] = self.outputs(self.t, self.x, self.u)

    # ---- optional, for the monolithic and hybrid masters (module docstring) -----------------
    def state_nominal(self) -> np.ndarray:
        """Typical magnitude of each state (FMI ``nominal``): absolute tolerance = rtol x nominal.

        The default is |x0|, 1 where x0 is 0; a component whose states start at 0 but live on
        another scale (volumes in m^3, gaps in m) overrides it.
        """
        x0 = np.abs(np.asarray(self.x, float))
        return np.where(x0 > 0, x0, 1.0)

    def jacobian(self, t: float, x: np.ndarray, u: np.ndarray):
        """(df/dx, df/du, dg/dx, dg/du), or None when the component cannot give it."""
        return None

    def held_inputs(self) -> dict[str, float]:
        """Inputs sampled and held every T seconds (name -> T; module docstring); none by default."""
        return {}

    def discrete_state(self) -> np.ndarray:
        """Values that change only at events (a mode, a latched count): a CasADi form with a
        fourth argument d, f(t, x, u, d), receives them; none by default."""
        return _NO_INDICATORS

    def casadi_form(self):
        """The continuous form as a CasADi Function f(t, x, u) -> (dx/dt, y) (SX), or None
        (f(t, x, u, d) with d = ``discrete_state()`` for a component with modes).  When every continuous component of a hybrid run gives one, the master composes
        them over the connections into one compiled right-hand side with its exact Jacobian."""
        return None

    def event_indicators(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """State-event indicators z(t, x, u); an event is a sign change of one entry."""
        return _NO_INDICATORS

    def casadi_indicators(self):
        """``event_indicators`` as a CasADi Function z(t, x, u) (z(t, x, u, d) with modes), or None.
        When every block component with indicators gives one, the compiled RODAS4 step loop runs
        to the next event in C, checking them after every step."""
        return None

    def time_event(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The state after the block's time event at ``t`` (this component's or another's): re-set
        what is due at t, leave the rest; x unchanged by default.  What it changes besides x
        must show in ``discrete_state`` (the block is reloaded only when one of them changed)."""
        return x

    def state_event(self, t: float, x: np.ndarray, u: np.ndarray, which: np.ndarray) -> np.ndarray:
        """The state after the state events ``which`` (booleans over z) at ``t``."""
        return x

    def compiled_time_event(self):
        """``next_event_time`` and ``time_event`` as data the compiled step loop applies without
        Python (a kind of cosim.masters.compiled_events: ``LevelCounter``, ``OnInputChange``), or
        None (the default: the hybrid master returns to Python at this component's events).  The
        data must give the same event times and states as the methods, to the bit."""
        return None


_NO_INDICATORS = np.zeros(0)


class DiscreteComponent(Component):
    """A sampled component: ``sample(t_k, u)`` runs at each instant t_k + sample_offset, t_k =
    k * sample_period, with the inputs u there.

    A step from ``t`` to ``t + dt`` processes every sample instant in [t, t + dt), with the
    inputs extrapolated to it, so the component works at any macro step.
    """

    idle_if_inputs_unchanged: ClassVar[bool] = False

    def _do_step(self, t, dt):
        T, h = self.sample_period, self.sample_offset
        eps = 1e-9 * T
        k = math.ceil((t - h - eps) / T)
        while k * T + h < t + dt - eps:
            status = self.sample(k * T, self.input_at(k * T + h - t))
            if status is not None and status > Status.WARNING:
                return status
            k += 1
        return Status.OK

    @abstractmethod
    def sample(self, t_k: float, u: np.ndarray) -> Status | None:
        """Process the sample instant ``t_k`` with inputs ``u``; write ``self.y``."""

"""Event-driven hybrid master: the continuous plant co-integrated, discrete parts at their events.

Three kinds of components (DESIGN 3):

* **continuous** (:class:`~cosim.component.ContinuousComponent`): their states are stacked
  into one ODE dX/dt = F(t, X) (:class:`~cosim.masters.block.ContinuousBlock`) and
  integrated by one implicit, error-controlled solver (scipy's Radau, L-stable order 5, BDF,
  or the Rosenbrock RODAS4 of cosim.masters.rodas) with the Jacobian assembled over the connection graph from the components' own
  Jacobians (analytic, or forward differences of one component at a time).  Error control covers every state: the local
  error of state i is held below rtol |X_i| + atol_i, atol_i = rtol * max(nominal_i,
  max |X_i| so far) (``state_nominal``; a scalar ``atol`` overrides it), so outputs, which are functions of the states and
  the (piecewise constant) outside inputs, are error controlled too.  The solver is handed
  ``rtol = safety * tolerance`` (``safety`` = 0.1): a local tolerance gives a global error
  a few times larger over many steps (Hairer, Norsett & Wanner, "Solving ODEs I", II.4).
  Inputs a block component holds (``held_inputs``: the valves' DAC at 1 kHz) are latched at
  their hold instants k T: a controller command written at a frame reaches the valve's
  continuous form at the next DAC update, as it does in ``do_step``, and that instant (not the
  frame) is where the solver restarts.
* **discrete** (:class:`~cosim.component.DiscreteComponent` or a ``sample_period``): stepped
  only at their own event instants ``next_event_time`` (FMI 2 event mode; FMI 3 clocks), in
  the topological order so a camera frame reaches the controller sampling at the same
  instant.  An event step is ``do_step(t_prev, t_e - t_prev + delta)``: it processes what
  is due at t_e and leaves the outputs valid from t_e on (delta = ``event_delta``, 1 ns,
  only puts t_e inside the half-open sample window).  A component with
  ``idle_if_inputs_unchanged`` whose inputs equal those of its previous event is not stepped.
  **Sample reads.**  A component whose sample instants only read its inputs
  (``reads_at_samples``: the camera's exposure midpoint; its outputs change at its deliveries,
  ``output_event_time``) has no event at those instants: the solver steps over them, and after
  the solver step that covers an instant t_s (t_old < t_s <= t_new, before a state event located
  in that step) the block is loaded at (t_s, X(t_s)) from that step's interpolant (RODAS4's cubic
  Hermite on the step's end values and slopes, scipy's collocation polynomial for Radau/BDF) and
  the component takes ``do_step(t_prev, t_s + delta - t_prev)`` with the inputs gathered there.
  Nothing else sees the block at t_s, so no other component's input changes.  Accuracy: the
  Hermite interpolant's error on a step of size h is O(h^4 y^(4)) and is not error controlled,
  unlike a step end; the inputs read are the cell's position and shape, a slow mode (tests:
  the interpolated inputs against an exact solution).  Off (the instants are events, as in every
  other master) with co-simulation parts (a rollback would redo a read), with CVODES (one call
  per interval, no per-step interpolant), without continuous states (no solver steps) and with
  ``sample_reads=False``.
* **co-simulation only** (FMUs, the full FSI cell, components with an exact ``do_step`` but
  no continuous form, and continuous ones named in ``co_simulate``): stepped at communication points t_k = k * step (and at events), after
  the block, with inputs interpolated linearly between the block's t_k and t_k+1 values
  (first-order hold, exact for a linear input).  A step that returns DISCARD is rolled back
  (every component and the solver) and retried with half the communication step, which
  then doubles back to ``step`` over the next steps.

Solver choice (measured, see BENCHMARKS.md): scipy Radau is the default
because it meets the tolerance where BDF does not (undamped oscillator: BDF's global error
exceeds 3 x tol at every tolerance 1e-2 .. 1e-6; bouncing ball: impacts off by up to 4e-6 s
with BDF, < 1e-12 s with Radau); ``method: BDF`` is ~1.7x faster on bench_fluidic_valve at
tolerance 1e-3 (fewer right-hand sides per step) and may be chosen there.  The right-hand
side and the Jacobian are compiled: when every block component gives a CasADi form
(``casadi_form``: chip, valves, pumps, voltage profiles), the block is composed into one
CasADi function with its exact Jacobian (cosim.masters.block_casadi; ``compiled: false``
keeps the component-by-component numpy path, ``jit: true`` compiles to machine code at
set-up).  Measured on hold_and_ramp (ideal camera, 4 s, load ~8 on 2 cores): one chip
right-hand side 0.4-0.8 ms in numpy, 4 us jit-compiled; the whole run 9.7 s -> 4.2 s (SX
virtual machine) -> 3.2 s (jit).  Radau's Newton matrices are factorised and solved by LAPACK's
getrf/getrs directly (``lapack_lu``; scipy.linalg's lu_factor/lu_solve cost ~0.3 ms a call in
wrappers on the main job's 29-state block, getrf + getrs ~0.02-0.05 ms).

``method: CVODES`` (SUNDIALS through CasADi, ``CvodesInterval``) integrates each
communication interval in one compiled call from a cold start; it needs the compiled block.
State events: the indicators are evaluated on CVODES's output grid (``event_grid`` points per
interval, default 4); an interval where one changes sign is redone by Radau with root finding
(the rest of the run stays with CVODES).  Measured (BENCHMARKS.md, issue 14 fourth session): on bench_fluidic_valve
(0.15 s) 1.3-2x faster than Radau at equal error, its error per tolerance larger (4.9 at 1e-5
with rtol = 0.1 tol, hence ``CVODES_SAFETY``).  On the main job with transport and cell
co-integrated (issue 14 eighth session, 12 s, ideal camera, one process): simulation CPU 7.3 s
at tolerance 1e-3 and 8.3 s at 1e-4 against Radau's 8.3 s, at a cell-trajectory error of 0.146 /
0.027 um against Radau's 0.021 um (1199 intervals in one call, 2 redone): no gain at equal error,
every interval restarts its BDF at order 1.

``method: Rodas`` (cosim.masters.rodas: RODAS4, Rosenbrock, order 4, L-stable) takes one
Jacobian, one LU and six right-hand sides per step, no Newton iteration; its global error per
tolerance on the oscillator is 4.2-4.8 with rtol = 0.1 tol, so it is handed rtol = 0.03 tol
(``RODAS_SAFETY``): 1.25-1.44 tol over 1e-2 .. 1e-6.  On the main job it is faster than Radau
at a smaller trajectory error (BENCHMARKS.md, issue 14 eighth session).  With a compiled block the whole
step runs in C (cosim.masters.compiled_rodas: generated with the block's F, J and F_t, built by
gcc once per block signature and cached outside the run; ``compiled_step: false`` keeps the
Python step, which is also the fallback when no compiler works); the step loop to the next event
runs in the same C library (one call per event interval, the indicators checked after every step;
the master option ``compiled_loop=False`` keeps one call per step).  Interleaved on the main job
(13 s, ideal camera, issue 14 ninth session): simulation CPU 0.56x the Python step's at the
same cell-trajectory error; a cache miss costs ~10 s of gcc CPU at set-up.

Block events without Python (``block_events``, default on; cosim.masters.compiled_events): when every
block component with a schedule or a time event gives it as data (``compiled_time_event``: the
pulse pumps' micro-steps as level counters, the transport's release as an input edge) and the DAC
holds are the block's ``held_inputs``, the master steps that end at a latch, a micro-step or
``step`` run in the compiled library (``rodas_events``: the same proposal, restart, latch and time
events as here, in the same floating-point operations), and Python only loads, checks and records
their rows; Python takes the steps that end at an event of a component outside the block (a frame),
and a frame's settle (load and time events after the commands changed) becomes the next C call's
first row.  Measured on the main job (16 s, ideal camera, scenarios/results/bench/i14_s13c): every
recorded array sha256-identical to the Python loop.

The main job (hold_and_ramp) has every physical part in the block: pumps, chip, valves, the
cell transport and the reduced cell (their continuous forms, issue 14 seventh session), so its
master steps only at events (frames, controller samples, DAC latches, pump micro-steps) and at
``step`` at most; measured over 12 s: 100 master steps per device second against 560 with
transport and cell co-simulated at 2 ms, at a cell-trajectory error of 0.015 um RMS against 0.019
(BENCHMARKS.md).  ``co_simulate`` names continuous components to step as co-simulation parts
instead (the A/B against that, and CVODES).

Every communication point and every event is the end of a solver step (the solver's bound
moves to it): values handed to other components at events are the error-controlled step ends,
never Radau's dense output between its collocation points, which is not error controlled (read
there, the valve current's 0.1 ms transient after a command step came out interpolated over
a ~0.1 s step, and the main job lost the cell before capture).  The one exception is a sample
read (above): it changes no other component's input, and the main job's camera reads the cell's
position and shape, a slow mode (scenarios/results/bench/i14_s14a: the cell path equal to the one
with the midpoint as an event to 1e-12 m at tolerance 1e-6, ideal DACs).  The solver restarts (a new
solver object) only at a time event of a block component (a profile breakpoint is a
discontinuity of F; its ``time_event`` may re-set states there) and where the block's outside inputs changed
(RODAS4 restarts in place, ``Rodas.reset``; scipy's solvers are made anew).  State events (``event_indicators``) are located on
the dense output by Brent's method to ``event_tol`` (1e-12 s) and the state is re-set by
``state_event``.  A restart keeps the last Jacobian and the last step size, and a step cut
short by the bound keeps the size the solver wanted (Radau; the solver re-evaluates the
Jacobian when Newton does not converge and controls the step as usual).  Guards: a step that does not advance time (t + h == t) and more than
``max_steps`` solver steps raise ComponentError.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import BDF, Radau
from scipy.linalg.lapack import dgetrf, dgetrs, zgetrf, zgetrs
from scipy.optimize import brentq

from ..component import Component, ComponentError, ContinuousComponent, DiscreteComponent, Status
from .base import Master
from .block import ContinuousBlock
from . import compiled_events as ce
from .compiled_rodas import CompiledRodas, kernel_for
from .rodas import Rodas

SOLVERS = {"Radau": Radau, "BDF": BDF, "Rodas": Rodas, "CVODES": None}


def lapack_lu(solver) -> None:
    """Give a scipy Radau/BDF solver (dense Jacobian) LAPACK's getrf/getrs for its Newton
    matrices.  The same factorisation and solve as scipy.linalg's lu_factor/lu_solve, which
    it calls through wrappers costing ~0.3 ms a call on a 14-30-state matrix (getrf
    + getrs: ~0.05 ms; tens of thousands of calls per run)."""
    def lu(A):
        solver.nlu += 1
        f = zgetrf if np.iscomplexobj(A) else dgetrf
        LU, piv, _info = f(A, overwrite_a=True)
        return LU, piv

    def solve_lu(LU, b):
        f = zgetrs if np.iscomplexobj(LU[0]) else dgetrs
        return f(LU[0], LU[1], b, overwrite_b=True)[0]
    solver.lu, solver.solve_lu = lu, solve_lu


RODAS_SAFETY = 0.3    # on top of ``safety``: with rtol = 0.1 tol RODAS4's global error on the two-mass oscillator was 4.2-4.8 tol at 1e-2 .. 1e-6
CVODES_SAFETY = 0.3   # on top of ``safety``: with rtol = 0.1 tol CVODES's global error on bench_fluidic_valve was 4.9 tol at 1e-5 (40 ms)


def sign_changed(z_a: list, z_b: list) -> bool:
    """Whether some indicator nonzero in z_a has another sign in z_b (np.sign(z_b) != np.sign(z_a),
    NaN included), on Python floats: a few indicators per solver step cost less than the array
    operations."""
    for a, b in zip(z_a, z_b):
        if a != 0 and (a != a or (not b > 0 if a > 0 else not b < 0)):
            return True
    return False


class CvodesInterval:
    """CVODES (SUNDIALS; variable-order BDF, Newton on CasADi's exact Jacobian) over one
    interval [t0, t0 + h] of the compiled block, from a cold start each call (an interval ends
    at a communication point or an event, where the outside inputs P may jump).

    The block is integrated in scaled time and states, tau = (t - t0) / h in [0, 1] and
    z = X / s (s: the states' nominal values), dz/dtau = h F(t0 + tau h, s z, P) / s, so one
    compiled integrator serves every interval and CVODES's scalar absolute tolerance is the
    per-state atol_i = rtol s_i of the Radau path.  The states are returned at tau = j / grid,
    j = 1 .. grid (CVODES's own interpolant between its steps), where the master checks the
    state-event indicators."""

    def __init__(self, compiled, scale: np.ndarray, rtol: float, max_steps: int, grid: int = 1):
        import casadi as ca
        n, n_p = len(scale), len(compiled._p)
        z, tau, q = ca.SX.sym("z", n), ca.SX.sym("tau"), ca.SX.sym("q", 2 + n_p)
        s = ca.DM(scale)
        ode = q[1] * compiled.F(q[0] + tau * q[1], s * z, q[2:]) / s
        self.taus = np.arange(1, grid + 1) / grid
        self.fun = ca.integrator("block_cvodes", "cvodes", {"x": z, "p": q, "t": tau, "ode": ode}, 0.0,
                                 list(self.taus), {"abstol": rtol, "reltol": rtol, "max_num_steps": int(max_steps)})
        self.scale = np.asarray(scale, float)
        self._p = compiled._p

    def __call__(self, t0: float, t1: float, X: np.ndarray) -> np.ndarray:
        """The states at t0 + tau_j (t1 - t0), one column per grid point (the last at t1)."""
        q = np.concatenate([[t0, t1 - t0], self._p])
        z = self.fun(x0=X / self.scale, p=q)["xf"]
        return np.asarray(z, float).reshape(len(self.scale), -1) * self.scale[:, None]


def classify(system, co_simulate=()) -> tuple[list[str], list[str], list[str]]:
    """(continuous, discrete, co-simulation-only) component names, in system order; the
    continuous components named in ``co_simulate`` are stepped as co-simulation-only ones."""
    unknown = set(co_simulate) - set(system.components)
    if unknown:
        raise ValueError(f"co_simulate names no component: {sorted(unknown)}")
    cont, disc, cosim = [], [], []
    for name in system.order:
        comp = system.components[name]
        if name in co_simulate:
            cosim.append(name)
        elif isinstance(comp, ContinuousComponent):
            cont.append(name)
        elif isinstance(comp, DiscreteComponent) or comp.sample_period:
            disc.append(name)
        else:
            cosim.append(name)
    return cont, disc, cosim


class HybridMaster(Master):
    name = "hybrid"

    def __init__(self, system, step, extrapolation=0, tolerance=1e-4, method="Radau", max_steps=10_000_000,
                 safety=0.1, event_delta=1e-9, event_tol=1e-12, min_step=1e-12, atol=None, compiled=True,
                 jit=False, co_simulate=(), event_grid=4, compiled_step=True, compiled_loop=True,
                 block_events=True, sample_reads=True):
        if method not in SOLVERS:
            raise ValueError(f"hybrid method must be one of {sorted(SOLVERS)}, got {method!r}")
        cont, disc, cosim = classify(system, tuple(co_simulate or ()))
        self.needs_rollback = bool(cosim)
        super().__init__(system, step, extrapolation)
        self.block = ContinuousBlock(system, cont)
        self.compiled = bool(compiled) and self.block.compile(bool(jit))
        self._inside = frozenset(self.block.names)
        self._modal = [n for n, c in zip(self.block.names, self.block.comps) if len(c.discrete_state())]
        self.discrete, self.cosim = disc, cosim
        self.tolerance, self.safety = float(tolerance), float(safety)
        self.solver_class = SOLVERS[method] or Radau   # CVODES: Radau redoes an interval with a state event
        self._keeps_step = self.solver_class in (Radau, Rodas)   # solvers whose step size survives a restart
        self._cvodes = None
        c = self.block.compiled
        self._kernel = kernel_for(c.F, c.J, c.Ft, c.G, c.Z) if method == "Rodas" and self.compiled and compiled_step \
            else None
        if self._kernel is not None:
            c.bind(self._kernel)     # the block's F and G in the same C library
        # the step loop in C to the next event (indicators compiled, or called back in Python)
        self._loop_in_c = self._kernel is not None and bool(compiled_loop)
        if method == "CVODES":
            if not self.compiled:
                raise ValueError("hybrid method CVODES needs a compiled block (every component with a CasADi form)")
            scale = np.concatenate([np.asarray(c.state_nominal(), float) for c in self.block.comps])
            self._cvodes = CvodesInterval(self.block.compiled, scale, CVODES_SAFETY * self.safety * self.tolerance,
                                          max_steps, int(event_grid) if self.block.has_indicators else 1)
        self.cvodes_intervals = self.redone_intervals = 0
        self.max_steps, self.event_delta, self.event_tol = int(max_steps), float(event_delta), float(event_tol)
        self.min_step = float(min_step)
        self.atol = None if atol is None else float(atol)
        self.solver_steps = 0
        self.restarts = 0
        self.samples = {n: 0 for n in disc}
        self.block_event_steps = 0        # master steps taken in C (``_block_events``)
        self.settles_in_c = 0             # frames whose settle the C loop finished (``_deferred``)
        # a step's load and time events after a change of the block's outside inputs left by ``_settle``
        # to the next call of the C loop (its first row), when the changed inputs are data to it
        self._may_defer, self._deferred = False, None
        comps = system.components
        # outside the block, the components whose next event is kept in a table (``_next``) until
        # they are stepped; those with direct feedthrough take inputs at every refresh: asked every time
        self._tabled = [n for n in disc + cosim if not comps[n]._feedthrough]
        # some component outside the block has outputs with direct feedthrough (``_refresh``)
        self._refreshed_outside = any(self._inside.isdisjoint(g) for g, _loop in system._refresh_plan)
        # the block components with a schedule (``next_event_time`` of their own, or a sample period)
        self._scheduled = [c for c in self.block.comps
                           if type(c).next_event_time is not Component.next_event_time or c.sample_period]
        self._asked = [n for n in disc + cosim if comps[n]._feedthrough]
        # tabled components whose sample instants only read their inputs: stepped there from the
        # solver's interpolant without an event (module docstring, sample reads)
        self._readers = [n for n in self._tabled if comps[n].reads_at_samples and comps[n].sample_period] \
            if sample_reads and not cosim and method != "CVODES" and self.block.n else []
        # the event schedule of each component outside the block (a reader's: without its samples)
        self._schedule = {n: comps[n].output_event_time if n in self._readers else comps[n].next_event_time
                          for n in disc + cosim}
        self.sample_reads = 0
        self._rtol = self.safety * self.tolerance * (RODAS_SAFETY if self.solver_class is Rodas else 1.0)
        # the block's events in C between the events of the components outside it (compiled_events)
        self._plan = ce.plan(self) if block_events else None

    # ---- set-up ------------------------------------------------------------------------------
    def initialize(self, t0=0.0):
        super().initialize(t0)
        self._X = self.block.stack()
        self._scale = np.concatenate([np.asarray(c.state_nominal(), float) for c in self.block.comps]) \
            if self.block.comps else np.zeros(0)
        self._solver, self._pending, self._z_t = None, None, None
        self._rodas = None    # the RODAS4 solver object, reset at every restart
        self._J, self._last_h = None, None
        self._outside = None
        self._h_comm = self.h
        self._last_inputs = {}
        self._next = {}
        self._reads = {}
        self._bound_at = None
        self.block.latch(t0, every=True)
        self.block.load(t0, self._X)
        self._events(t0)
        comps = self.system.components
        self._reads = {n: comps[n].next_sample_time(comps[n].t) for n in self._readers}
        self._next_read = min(self._reads.values(), default=math.inf)
        self._settle(t0)

    # ---- the solver ----------------------------------------------------------------------------
    def _bound(self, t):
        """The next time event of a block component (a discontinuity of F), or infinity; once
        per t and block load (a pulse pump's next micro-step is computed from its state)."""
        key = (t, self.block.loads)
        if self._bound_at != key:
            te = np.inf
            for comp in self._scheduled:
                e = comp.next_event_time(t)
                if e is not None and t < e < te:
                    te = e
            self._bound_at, self._bound_te = key, te
        return self._bound_te

    def _start(self, t, X, t_bound, keep_step=True):
        self._scale = np.maximum(self._scale, np.abs(X))
        rtol = self._rtol
        atol = rtol * self._scale if self.atol is None else self.atol
        self._block_event = self._bound(t)
        keep = self._last_h is not None and keep_step
        opts = {"first_step": min(self._last_h, t_bound - t)} if keep else {}
        self._jac_calls = 0
        if self._rodas is not None:      # RODAS4 restarts in place (its buffers and bindings kept)
            self._rodas.reset(t, X, t_bound, rtol, atol, **opts)
            self._solver = self._rodas
        elif self._kernel is not None:     # the whole step in C (cosim.masters.compiled_rodas)
            c = self.block.compiled
            self._solver = self._rodas = CompiledRodas(self._kernel, self.block.rhs, t, X, t_bound, c._p,
                                                       counter=self.block, rtol=rtol, atol=atol,
                                                       nz=self.block.n_indicators, **opts,
                                                       indicators=None if c.loop_in_c else self.block.indicators)
        elif self.solver_class is Rodas:   # a Rosenbrock step needs the Jacobian at its own start
            ft = self.block.compiled.time_derivative if self.compiled else None
            self._solver = self._rodas = Rodas(self.block.rhs, t, X, t_bound, rtol=rtol, atol=atol,
                                               time_derivative=ft, **opts,
                                               jac=lambda t, y: self.block.jacobian(t, y, self._scale))
        else:
            self._solver = self.solver_class(self.block.rhs, t, X, t_bound, rtol=rtol, atol=atol,
                                             jac=self._jacobian, **opts)
            lapack_lu(self._solver)     # the block Jacobian is dense
        if keep and self._keeps_step:   # the size it wanted before the restart (BDF's differences are scaled to h)
            self._solver.h_abs = self._last_h
        self._dense = None
        self._z, self._z_t = self.block.indicators(t, X), t
        self.restarts += 1

    def _jacobian(self, t, y):
        """dF/dX for the solver.  At a restart (the first call) the last one is reused: an
        event changes the block's inputs, rarely its Jacobian much, and the solver asks again
        (a fresh one) when its Newton iteration does not converge."""
        self._jac_calls += 1
        if self._jac_calls == 1 and self._J is not None:
            return self._J
        self._J = self.block.jacobian(t, y, self._scale)
        return self._J

    def _step_solver(self, t):
        s = self._solver
        t_old, wanted = s.t, s.h_abs
        msg = s.step()
        self.solver_steps += 1
        if s.status == "failed" or msg is not None:
            raise ComponentError(self.block.names[0], f"hybrid solver failed at t = {t_old:.6g} s: {msg}")
        if not s.t > t_old:
            raise ComponentError(self.block.names[0], f"hybrid solver step does not advance time at t = {t_old:.9g} s")
        if self.solver_steps > self.max_steps:
            raise ComponentError(self.block.names[0], f"hybrid master exceeded max_steps = {self.max_steps} at t = {s.t:.6g} s")
        self._dense = s.dense_output()
        if self._keeps_step and s.t == s.t_bound and s.t - t_old < wanted:
            s.h_abs = max(s.h_abs, wanted)   # cut short by the bound, not by the error: keep the size
        self._last_h = s.h_abs

    def _run_solver(self):
        """The compiled step loop (``CompiledRodas.run``) from the solver's time to its bound or to
        the first step whose end shows an indicator sign change; that step's root is then located
        on its Hermite interpolant as after a single step (``_root``)."""
        s = self._solver
        t_old = s.t
        cap = 1 if self._next_read <= s.t_bound else min(self.max_steps - self.solver_steps + 1, 2 ** 31 - 1)
        try:
            steps, changed = s.run(self._z, cap)
        except RuntimeError as exc:
            raise ComponentError(self.block.names[0], f"hybrid solver failed after t = {t_old:.6g} s: {exc}") from None
        self.solver_steps += steps
        if self.solver_steps > self.max_steps:
            raise ComponentError(self.block.names[0], f"hybrid master exceeded max_steps = {self.max_steps} at t = {s.t:.6g} s")
        self._last_h = s.h_abs
        if changed:        # located as after a single step (the Python indicators on the interpolant)
            self._dense = s.dense_output()
            self._z = s.z_old.copy()
            self._pending = self._root(s.t_old, s.t)
            if self._pending is None:
                self._z = self._z_next
        elif self.block.has_indicators:
            self._z = s.z.copy()

    def _state_at(self, t):
        s = self._solver
        if t == s.t:
            return s.y.copy()
        return self._dense(t)

    def _root(self, a, b):
        """The first state event in (a, b] on the dense output, as (t_e, which), or None."""
        z_a = self._z
        z_b = self.block.indicators(b, self._state_at(b))
        self._z_next = z_b
        if not sign_changed(z_a.tolist(), z_b.tolist()):
            return None
        change = (z_a != 0) & (np.sign(z_b) != np.sign(z_a))
        roots = np.full(len(z_a), np.inf)
        for i in np.flatnonzero(change):
            f = lambda s, i=i: self.block.indicators(s, self._dense(s))[i]  # noqa: E731
            roots[i] = b if f(b) == 0 else brentq(f, a, b, xtol=self.event_tol, rtol=4 * np.finfo(float).eps)
        te = float(roots.min())
        return te, roots <= te + 10 * self.event_tol

    def _integrate(self, t, t_end):
        """Advance the block from t to t_end or to the first state event before it; return the
        time reached.  t_end is the solver's bound, so every communication point and event is
        the end of an error-controlled step (Radau's dense output between its collocation
        points is not error controlled: read there, a fast mode of a long step comes out
        interpolated over the whole step)."""
        if len(self._X) == 0:
            self.block.load(t_end, self._X)
            return t_end
        if self._cvodes is not None and self._solver is None and self._cvodes_interval(t, t_end):
            return t_end
        if self._solver is None:
            self._start(t, self._X, t_end)
        else:   # an event time computed from the state (a stepper's next micro-step) as propose() saw it
            self._block_event = self._bound(t)
        s = self._solver
        if s.t < t_end and s.t_bound != t_end:
            s.t_bound, s.status = t_end, "running"
        while True:
            if self._pending is not None and self._pending[0] <= t_end:
                te, which = self._pending
                self._pending = None
                X = self.block.apply_state_events(te, self._dense(te), which)
                self.block.load(te, X)
                self._X = X
                self._start(te, X, t_end, keep_step=False)   # a fresh first step: no skipping a bounce
                self._z[which] = 0.0   # fired: no second event on the way out of the root
                return te
            if s.t >= t_end or s.status != "running":
                break
            if self._loop_in_c:
                self._run_solver()
            else:
                a = s.t
                self._step_solver(a)
                self._pending = self._root(a, s.t)
                if self._pending is None:
                    self._z = self._z_next
            if self._next_read <= s.t:
                self._read_samples(s.t if self._pending is None else self._pending[0], s.dense_output())
        self._X = s.y.copy()
        self.block.load(s.t, self._X, outside=False)   # held over the interval: as the solver saw them
        self._z_t = s.t
        if s.t >= self._block_event:      # a block time event: F is discontinuous there, states may be re-set
            self._X = self.block.apply_time_events(s.t, self._X, loaded=True)
            self._solver = None
        if self._cvodes is not None:      # the interval with the state event is done: CVODES again
            self._solver = None
        return s.t

    def _cvodes_interval(self, t, t_end):
        """The interval [t, t_end] in one CVODES call; False (nothing changed) when an
        indicator changes sign at one of its grid points: Radau then redoes the interval and
        locates the state event."""
        block_event = self._bound(t)   # from the state at t (a pulse pump's next micro-step)
        Xs = self._cvodes(t, t_end, self._X)
        if self.block.has_indicators:
            z = self._z if self._z_t == t else self.block.indicators(t, self._X)
            for tau, X in zip(self._cvodes.taus, Xs.T):
                z_next = self.block.indicators(t + tau * (t_end - t), X)
                if ((z != 0) & (np.sign(z_next) != np.sign(z))).any():
                    self.redone_intervals += 1
                    return False
                z = z_next
            self._z, self._z_t = z, t_end
        self._X = Xs[:, -1].copy()
        self.solver_steps += 1
        self.cvodes_intervals += 1
        self.block.load(t_end, self._X)
        if t_end >= block_event:       # a block time event ends the interval: states re-set there
            self._X = self.block.apply_time_events(t_end, self._X)
            self.block.load(t_end, self._X)
        return True

    # ---- discrete and co-simulation components -------------------------------------------------
    def _events(self, t):
        """Event mode at t: step every discrete component that has an event at t, in order.  Whether
        it has one: its next event from the table (``propose`` or ``_table`` put it there; a schedule
        gives the same answer until the component is stepped, the contract of
        ``Component.next_event_time``), else asked, within 1e-12 max(1, |t|) of t."""
        system, table, last = self.system, self._next, self._last_inputs
        comps, due_by = system.components, t + 1e-12 * max(1.0, abs(t))
        for name in self.discrete:
            comp = comps[name]
            first = name not in last
            if not first:     # due at t?
                te = table[name] if name in table else self._schedule[name](comp.t)
                if te is None or not te <= due_by:
                    continue
            table.pop(name, None)
            if comp.idle_if_inputs_unchanged:
                u = system.gather_inputs(name)
                if not first and np.array_equal(u, last[name]):
                    comp.t = t + self.event_delta
                    continue
                last[name] = u
                comp.set_input_vector(u)
            else:            # the inputs are not compared: set from the sources in one pass
                last[name] = None        # stepped once: no longer first
                system.feed_inputs(name)
            start = min(comp.t, t) if name not in self._reads else comp.t   # a read at t stepped it to t + delta
            self.step_component(name, start, t + self.event_delta - start)
            self.samples[name] += 1

    def _read_samples(self, t_end, dense):
        """Every reader's sample instants t_s <= ``t_end`` (the end of the solver step whose
        interpolant is ``dense``, or a state event inside it): the block loaded at (t_s, dense(t_s))
        and the reader stepped there (``_read_at``).  Leaves the block loaded at the last t_s: the
        caller loads it at the step's end before anything else reads it."""
        reads, block = self._reads, self.block
        for name in self._readers:
            while reads[name] <= t_end:
                ts = reads[name]
                block.load(ts, dense(ts), outside=False)
                self._read_at(name, ts)
        self._next_read = min(reads.values())

    def _read_at(self, name, ts):
        """Reader ``name`` stepped to its sample instant ``ts`` with the inputs from the block as
        loaded there (module docstring, sample reads); its next instant into ``_reads``."""
        comp = self.system.components[name]
        self.system.feed_inputs(name)
        self.step_component(name, comp.t, ts + self.event_delta - comp.t)
        self.sample_reads += 1
        self._reads[name] = comp.next_sample_time(ts + self.event_delta)

    def _refresh(self):
        """Feedthrough outputs outside the block, in dependency order (the block's own are
        made consistent by ``block.load``, which every path runs before they are read)."""
        self.system.refresh_outputs(skip=self._inside)

    def _settle(self, t):
        """After events: the block restarts if its outside inputs changed (a discontinuity),
        and its components take the new inputs in event mode (``time_event``: the release)."""
        u = self.block.outside_inputs()
        before = self._outside
        changed = before is None or u != before
        if changed and self._solver is not None:
            self._solver, self._pending = None, None
        self._outside = u
        if changed and self._may_defer and self._plan.defers(before, u):
            self.block.compiled.set_outside()      # the load and the time events: the C loop's first row
            self._deferred = t
        elif changed:      # else the block is as _integrate (or a rollback) loaded it at t
            self.block.load(t, self._X)
            self._X = self.block.apply_time_events(t, self._X, loaded=True)
        if self._refreshed_outside:
            self._refresh()

    def _cosim_step(self, t, h, before):
        comps = self.system.components
        for name in self.cosim:
            comp = comps[name]
            u1 = self.system.gather_inputs(name)
            u0 = before.get(name, u1)
            comp.set_input_vector(u0, (u1 - u0) / h)
            status = comp.do_step(t, h)
            self._next.pop(name, None)
            self.stats.component_steps[name] += 1
            if status > Status.WARNING:
                return name, status
        self._refresh()
        return None

    # ---- the step ------------------------------------------------------------------------------
    def _run_step(self, t, t_end, on_step):
        """The master's steps that end at block events only (DAC latches, pump micro-steps, steps
        at ``step``) in one C call when the block's events are data (``_block_events``), then the
        step that ends at an event outside the block as before."""
        if self._plan is None or self._rodas is None or self._pending is not None:
            return super()._run_step(t, t_end, on_step)
        t, code = self._block_events(t, t_end, on_step)
        if code == ce.TAKEN:
            return t
        if code != ce.INTEGRATED:
            return super()._run_step(t, t_end, on_step)
        ev = self._plan._ev     # the step C proposed and integrated, its block event known
        self._bound_at, self._bound_te = (t, self.block.loads), float(ev[ce.EV_BLOCK_EVENT])
        self._may_defer = True
        try:
            t += self._advance(t, ev[ce.EV_STEP])
        finally:
            self._may_defer = False
        if self._deferred is not None and not t < t_end - 1e-12 * max(1.0, abs(t_end)):
            self._settle_in_python(t, on_step)       # the run's last step: no C call after it
        elif self._deferred is None:                 # as ``advance`` and ``run``
            self._step_done(t, on_step)
        return t

    def _step_done(self, t, on_step):
        """A master step ended at t with the block loaded there: counted, checked, recorded
        (what ``advance`` and ``run`` do after a step)."""
        self.stats.steps += 1
        outputs = self.checked_outputs = self.system.output_vector()
        self._checks(t, outputs)
        if self._record is not None:
            self._record(t, outputs)
        if on_step:
            on_step(t)

    def _settle_in_python(self, t, on_step):
        """The load and time events ``_settle`` left to the C loop (``_deferred``), done in Python,
        and the checks and record of that step (the C loop is not called next)."""
        reached, self._deferred = self._deferred, None
        self.block.load(reached, self._X, outside=False)      # P as ``_settle`` set it
        self._X = self.block.apply_time_events(reached, self._X, loaded=True)
        self._step_done(t, on_step)

    def _table(self, t) -> list[float]:
        """The next events of the components outside the block, from the table (asked again once
        passed, as ``propose`` does)."""
        comps, table, times = self.system.components, self._next, []
        for name in self._tabled:
            te = table.get(name, t)
            if te is not None and te <= t:
                te = table[name] = self._schedule[name](max(comps[name].t, t))
            if te is not None:
                times.append(te)
        return times

    def _block_events(self, t, t_end, on_step):
        """``rodas_events`` from the master time t (cosim.masters.compiled_events): the steps it
        took are loaded, checked and recorded in order as ``advance`` and ``run`` do; returns (the
        master time, ``TAKEN``: the C loop stopped at a step boundary, ``INTEGRATED``: it integrated
        the next step, which ends at an outside event, and Python finishes it, ``PYTHON``: Python
        takes the next step, with a state event inside it or one the C loop did not take)."""
        plan, s, block = self._plan, self._rodas, self.block
        ev = plan.ev(self._table(t), list(map(self._reads.__getitem__, self._readers)))
        if ev is None or math.isnan(sum(self._outside)):   # NaN (or inf - inf): Python's settle restarts at every step
            if self._deferred is not None:
                self._settle_in_python(t, on_step)
            return t, ce.PYTHON
        settle = self._deferred is not None
        ev[ce.EV_SETTLE] = self._deferred if settle else np.nan
        self._deferred = None
        restart = self._solver is None
        ev[ce.EV_TM], ev[ce.EV_TEND], ev[ce.EV_H] = t, t_end, min(self.h, self._h_comm)
        ev[ce.EV_EPS] = 1e-12 * max(1.0, abs(t_end))
        ev[ce.EV_RESTART], ev[ce.EV_LAST_H], ev[ce.EV_RTOL] = restart, self._last_h, self._rtol
        ev[ce.EV_ATOL] = np.nan if self.atol is None else self.atol
        ev[ce.EV_MAX_STEPS], ev[ce.EV_SOLVER_STEPS], ev[ce.EV_RESTARTS] = self.max_steps, self.solver_steps, 0
        code = s.run_events(ev, self._scale, plan.rows, self._z, self._X if restart else None, plan.reads)
        self.solver_steps = int(ev[ce.EV_SOLVER_STEPS])
        self.restarts += int(ev[ce.EV_RESTARTS])
        self._last_h = float(ev[ce.EV_LAST_H])
        self._solver = None if ev[ce.EV_RESTART] else s
        rows, n = plan.rows, int(ev[ce.EV_ROWS])
        if code == 3:         # located in Python as after ``_run_solver`` (the reads in that step need it)
            self._locate_in_call()
        n_read = int(ev[ce.EV_READS])
        if n_read or (code == 3 and self._next_read <= s.t):
            self._reads_of_call(n_read, code == 3, n)
        if n:
            self.block_event_steps += n - settle
            self.settles_in_c += settle
            compiled, cut = block.compiled, 2 + block.n
            p = compiled._p
            for row in rows[:n - 1]:        # each step's states and outputs as ``advance`` leaves them (``on_step``
                p[:] = row[cut:]           # may read either), then the checks and the record as in ``advance``
                compiled.load_states(row[1], row[2:cut])
                self._step_done(row[0], on_step)
            row = rows[n - 1]               # the last one in full (the block's load count, y and u bound)
            p[:] = row[cut:]
            self._X = row[2:cut].copy()
            block.load(row[1], self._X, outside=False)
            self._step_done(row[0], on_step)
            latched = block.latched
            changed = False
            for key, m, *_rest in plan.holds:
                if latched[key] != p[m]:
                    latched[key], changed = p[m], True
            if changed:
                self._outside = block.outside_inputs()
        if code in (1, 2):
            raise ComponentError(block.names[0], f"hybrid solver failed after t = {s.t:.6g} s: "
                                 + ("step size does not advance time" if code == 1 else
                                    "the compiled block failed to evaluate"))
        if code == 4:
            raise ComponentError(block.names[0], f"hybrid master exceeded max_steps = {self.max_steps} at t = {s.t:.6g} s")
        if code != 3 and block.has_indicators:
            self._z = s.z.copy()
        if code == 0:
            return float(ev[ce.EV_TM]), ce.INTEGRATED
        return float(ev[ce.EV_TM]), ce.TAKEN if code == 5 and n else ce.PYTHON

    def _reads_of_call(self, n_read, sign_change, n_rows):
        """The sample reads of a call of the C loop: its rows (the block loaded at each (t_s, X, P)),
        then, after a sign change, the reads in that step up to the located root (``_pending``); the
        block reloaded at the master time when no row of the call follows."""
        plan, s, compiled = self._plan, self._rodas, self.block.compiled
        p, cut = compiled._p, 2 + self.block.n
        p_end = p.copy()
        for row in plan.reads[:n_read]:
            p[:] = row[cut:]
            compiled.load_outputs(row[1], row[2:cut])
            self._read_at(self._readers[int(row[0])], row[1])
        p[:] = p_end
        self._next_read = min(self._reads.values())
        if sign_change and self._next_read <= s.t:
            self._read_samples(s.t if self._pending is None else self._pending[0], self._dense)
        if not n_rows:
            self.block.load(float(self._plan._ev[ce.EV_TM]), self._X, outside=False)

    def _locate_in_call(self):
        """After the C loop stopped at a sign change: the root on the step's interpolant."""
        s = self._rodas
        self._dense = s.dense_output()
        self._z = s.z_old.copy()
        self._pending = self._root(s.t_old, s.t)
        if self._pending is None:
            self._z = self._z_next

    def propose(self, t, t_end):
        """The step to the next event: ``step``, a DAC latch, a block time event (``_bound``),
        the next event of a component outside the block (from the table, asked again once it
        has passed or the component was stepped)."""
        h = min(self.h, self._h_comm, t_end - t, self.block.next_latch(t) - t)
        te = self._bound(t) if self.block.comps else np.inf
        if te < t + h:
            h = te - t
        comps, table, schedule = self.system.components, self._next, self._schedule
        for name in self._tabled:
            te = table.get(name, t)
            if te is not None and te <= t:
                te = table[name] = schedule[name](max(comps[name].t, t))
            if te is not None and t < te < t + h:
                h = te - t
        for name in self._asked:
            comp = comps[name]
            te = comp.next_event_time(max(comp.t, t))
            if te is not None and t < te < t + h:
                h = te - t
        return h

    def _advance(self, t, h):
        if not t + h > t:
            raise ComponentError(self.block.names[0] if self.block.names else "hybrid",
                                 f"hybrid step does not advance time at t = {t:.9g} s (h = {h:.3g} s)")
        comps = self.system.components
        if self.cosim:   # the block's modes (the transport's phase) roll back with the co-simulation parts
            saved = ({n: comps[n].get_state() for n in self.cosim + self._modal}, self._X.copy(), self._solver,
                     self._pending)
            before = {n: self.system.gather_inputs(n) for n in self.cosim}
        rejected = False
        while True:
            reached = self._integrate(t, t + h)
            bad = self._cosim_step(t, reached - t, before) if self.cosim else None
            if bad is None:
                break
            states, X, solver, pending = saved
            for n, st in states.items():
                comps[n].set_state(st)
            self._X, self._solver, self._pending = X.copy(), None, None   # restart: the solver has moved on
            self._next.clear()
            self.block.load(t, self._X)
            self.stats.rejected_steps += 1
            self.stats.rollbacks += 1
            h = self._h_comm = 0.5 * (reached - t)
            rejected = True
            if h < self.min_step:
                raise ComponentError(bad[0], f"do_step returned {bad[1].name} down to the hybrid master's "
                                     f"min_step {self.min_step:g} s at t = {t:.6g} s")
        if self.cosim and not rejected:
            self._h_comm = min(self.h, 2.0 * self._h_comm)
        self._events(reached)
        self.block.latch(reached)
        self._settle(reached)
        return reached - t

    def run(self, t_end, t0=0.0, on_step=None, record=None):
        try:
            return super().run(t_end, t0, on_step, record)
        finally:
            self.stats.extra = self.stats_extra()

    def stats_extra(self) -> dict:
        return {"compiled": self.compiled, "compiled_step": self._kernel is not None,
                "step_compile_s": self._kernel.compile_s if self._kernel is not None else None,
                "solver_steps": self.solver_steps, "restarts": self.restarts, "nfev": self.block.nfev,
                "cvodes_intervals": self.cvodes_intervals, "redone_intervals": self.redone_intervals,
                "njev": self.block.njev, "block_event_steps": self.block_event_steps,
                "settles_in_c": self.settles_in_c, "sample_reads": self.sample_reads,
                "samples": dict(self.samples)}

"""The continuous components of a system as one ODE dX/dt = F(t, X) (model-exchange view).

X stacks the states of the block's components.  Evaluating F at (t, X) sets every block
component's state, computes the outputs of those without direct feedthrough from their
state, then those with feedthrough in dependency order (algebraic loops inside the block
are iterated by ``System``'s loop solver), gathers every input from the final outputs and
stacks the derivatives.  Inputs from components outside the block (discrete or
co-simulation components) are held at their current outputs: they are piecewise constant
between the events at which the master restarts the solver.

Inputs a component declares held (``held_inputs``: a DAC's zero-order hold) take the value
latched at the last instant k T of their period: ``latch(t)`` at those instants, and
``next_latch(t)`` is the next instant at which a held input's source differs from its latch
(a time event for the master).

Jacobian dF/dX, with A = df/dx, B = df/du, C = dg/dx, D = dg/du of the components
(``ContinuousComponent.jacobian``) and L the link matrix (u = L y + u_outside):

    dy/dX = (I - D L)^-1 C,      dF/dX = A + B L dy/dX

When a component gives no Jacobian, its own (A, B, C, D) are taken by forward differences
of that component alone (nx + nu evaluations of its f and g, ``component_fd_jacobian``)
and enter the same product: the sparsity of the connection graph is used exactly (L), and
a perturbation never re-evaluates the whole block.  Measured on bench_fluidic_valve this
replaced scipy's colored ``num_jac`` over the block, whose step factor also overflowed to
inf on the identically zero columns of integrator states (a singular LU; see
BENCHMARKS.md).
"""
from __future__ import annotations

import math

import numpy as np

from ..component import ContinuousComponent


class ContinuousBlock:
    """The stacked ODE of the continuous components ``names`` of ``system``."""

    def __init__(self, system, names: list[str]):
        self.system = system
        self.names = [n for n in system.order if n in set(names)]
        comps = system.components
        self.comps = [comps[n] for n in self.names]
        sizes = [len(c.x) for c in self.comps]
        bounds = np.cumsum([0] + sizes)
        self.slices = [slice(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]
        self.n = int(bounds[-1])
        inside = set(self.names)
        self._links = [system.links(n) for n in self.names]
        self._state_only = [k for k, c in enumerate(self.comps) if not c._feedthrough]
        self._plan = [(g, loop) for g, loop in system._refresh_plan if g[0] in inside]
        self.nfev = 0
        self.njev = 0
        self._build_maps()
        self._outside_links = [(k, i, src, o, f) for k, links in enumerate(self._links)
                               for i, src, o, f in links if id(src) not in self._ids]
        self._outside_keyed = [((k, i), src, o, f) for k, i, src, o, f in self._outside_links]
        self._modal = [c for c in self.comps if len(c.discrete_state())]
        self.loads = 0          # counts ``load``: what is computed from the loaded block is valid for one count
        self.compiled = None
        n_z = [len(c.event_indicators(c.t, c.x, c.u)) for c in self.comps]
        self.n_indicators = sum(n_z)
        self.has_indicators = self.n_indicators > 0
        self._z_slices = [slice(a, b) for a, b in zip(np.cumsum([0] + n_z[:-1]), np.cumsum(n_z))]
        self._with_indicators = [k for k, n in enumerate(n_z) if n]
        inside_fed = {(k, i) for k, links in enumerate(self._links) for i, src, o, f in links if id(src) in self._ids}
        self.holds = {(k, c.input_names().index(name)): float(T)     # a hold on a block signal: not applied
                      for k, c in enumerate(self.comps) for name, T in c.held_inputs().items()
                      if (k, c.input_names().index(name)) not in inside_fed}
        self.latched = {}
        source = {(k, i): (src, o, f) for k, links in enumerate(self._links) for i, src, o, f in reversed(links)}
        self._holds = [(key, T, *source.get(key, (None, 0, 1.0))) for key, T in self.holds.items()]
        self._hold_periods = {}      # T -> the held inputs of that period
        for key, T, src, o, f in self._holds:
            self._hold_periods.setdefault(T, []).append((key, src, o, f))
        self._with_time_event = [k for k, c in enumerate(self.comps)
                                 if type(c).time_event is not ContinuousComponent.time_event]

    # ---- held inputs (zero-order holds) ---------------------------------------------------------
    def latch(self, t: float, every: bool = False) -> None:
        """Take every held input whose hold instant k T is t (``every``: all of them, at the start):
        its source's output, or the input as set when it has no source."""
        comps = self.comps
        for T, held in self._hold_periods.items():
            if every or abs(t - round(t / T) * T) <= 1e-9 * T:
                for key, src, o, f in held:
                    self.latched[key] = src.y[o] * f if src is not None else comps[key[0]].u[key[1]]

    def next_latch(self, t: float) -> float:
        """The first hold instant after t at which a held input would change, or infinity."""
        te, comps, latched = np.inf, self.comps, self.latched
        for key, T, src, o, f in self._holds:
            if (src.y[o] * f if src is not None else comps[key[0]].u[key[1]]) != latched[key]:
                te = min(te, (math.floor(t / T + 1e-9) + 1) * T)
        return te

    def compile(self, jit: bool = False) -> bool:
        """Use the composed CasADi functions (cosim.masters.block_casadi) when every component
        gives a form; True if they are used."""
        from .block_casadi import compose
        self.compiled = compose(self, jit)
        return self.compiled is not None

    # ---- evaluation ---------------------------------------------------------------------
    def stack(self) -> np.ndarray:
        return np.concatenate([np.asarray(c.x, float) for c in self.comps]) if self.comps else np.zeros(0)

    def gather(self, k: int) -> np.ndarray:
        comp = self.comps[k]
        u = comp.u.copy()
        for i, src, o, f in self._links[k]:
            u[i] = src.y[o] * f
        for (kh, i), v in self.latched.items():
            if kh == k:
                u[i] = v
        return u

    def load(self, t: float, X: np.ndarray, outside: bool = True) -> None:
        """Set states to X and make every block output and input consistent at t; ``outside``
        False: the compiled block keeps the outside inputs of the last load (the end of a solver
        interval, over which they are held)."""
        self.loads += 1
        if self.compiled is not None:
            if outside:
                self.compiled.set_outside()
            self.compiled.load(t, X)
            return
        for comp, sl in zip(self.comps, self.slices):
            comp.x = X[sl]
            comp.t = t
        for k in self._state_only:  # outputs of the state (inputs: held ones from outside)
            comp = self.comps[k]
            comp.u[:] = self.gather(k)
            comp.y[:] = comp.outputs(t, comp.x, comp.u)
        comps = self.system.components
        for group, loop in self._plan:
            if loop:
                self.system._solve_loop(group)
            else:
                k = self.names.index(group[0])
                comp = comps[group[0]]
                comp.u[:] = self.gather(k)
                comp.y[:] = comp.outputs(t, comp.x, comp.u)
        for k, comp in enumerate(self.comps):
            comp.u[:] = self.gather(k)
            comp.du[:] = 0.0

    def rhs(self, t: float, X: np.ndarray) -> np.ndarray:
        self.nfev += 1
        if self.compiled is not None:     # outside inputs as set by the last load
            return self.compiled.rhs(t, X)
        self.load(t, X)
        if not self.comps:
            return np.zeros(0)
        return np.concatenate([c.derivatives(t, c.x, c.u) for c in self.comps])

    def outside_inputs(self) -> list[float]:
        """The block inputs that come from outside the block (a change is a discontinuity), as
        Python floats (compared as a list: NaN differs from itself, as in ``np.array_equal``)."""
        latched = self.latched
        return [float(latched[key]) if key in latched else src.y.item(o) * f     # the same double product
                for key, src, o, f in self._outside_keyed]

    def indicators(self, t: float, X: np.ndarray) -> np.ndarray:
        """The state-event indicators at (t, X), without loading the block (one per solver step
        and per root-finding iteration): the compiled Z when every component gives them in
        CasADi, else the components' own from the compiled block's inputs at (t, X)."""
        if not self.has_indicators:
            return np.zeros(0)
        if self.compiled is not None and self.compiled.Z is not None:     # every one in CasADi: one call
            return self.compiled.indicators(t, X)
        if self.compiled is not None:
            U = self.compiled.inputs(t, X)
            us = self.compiled._uslices
            return np.concatenate([self.comps[k].event_indicators(t, X[self.slices[k]], U[us[k]])
                                   for k in self._with_indicators])
        self.load(t, X)
        z = [c.event_indicators(t, c.x, c.u) for c in self.comps]
        return np.concatenate(z) if z else np.zeros(0)

    def apply_time_events(self, t: float, X: np.ndarray, loaded: bool = False) -> np.ndarray:
        """The states after a time event at t (each component's ``time_event``); ``loaded``:
        the block is already loaded at (t, X) with the current outside inputs."""
        return self._reinitialise(t, X, self._with_time_event, lambda k, c: c.time_event(t, c.x.copy(), c.u), loaded)

    def apply_state_events(self, t: float, X: np.ndarray, which: np.ndarray) -> np.ndarray:
        """The states after the state events ``which`` (indicators) at t (``state_event`` of
        each component with a fired indicator)."""
        z = self._z_slices
        fired = [k for k in self._with_indicators if which[z[k]].any()]
        return self._reinitialise(t, X, fired, lambda k, c: c.state_event(t, c.x.copy(), c.u, which[z[k]]))

    def _reinitialise(self, t, X, ks, new_state, loaded=False):
        """X with the slice of each component k in ``ks`` replaced by ``new_state(k, comp)``, the
        block loaded at (t, X) first (unless ``loaded``) and left loaded at (t, new X).  The
        reload is skipped when no state and no mode (``discrete_state``) changed: an event
        changes nothing else a component's outputs and derivatives see (``time_event``)."""
        if not loaded:
            self.load(t, X)
        modes = [list(c.discrete_state()) for c in self._modal]
        X_new = X.copy()
        comps, slices = self.comps, self.slices
        for k in ks:
            X_new[slices[k]] = new_state(k, comps[k])
        if X_new.tolist() != X.tolist() or any(m != list(c.discrete_state()) for m, c in zip(modes, self._modal)):
            self.load(t, X_new)
        return X_new

    # ---- Jacobian ------------------------------------------------------------------------
    def _build_maps(self):
        """Link matrix L (block inputs x block outputs, unit factors) from the connections."""
        self._ids = {id(c) for c in self.comps}
        ny = [len(c.y) for c in self.comps]
        nu = [len(c.u) for c in self.comps]
        self._yoff = np.cumsum([0] + ny)
        self._uoff = np.cumsum([0] + nu)
        where = {id(c): k for k, c in enumerate(self.comps)}
        L = np.zeros((self._uoff[-1], self._yoff[-1]))
        for i, links in enumerate(self._links):
            for ui, src, o, f in links:
                j = where.get(id(src))
                if j is not None:
                    L[self._uoff[i] + ui, self._yoff[j] + o] = f
        self.L = L

    def jacobian(self, t: float, X: np.ndarray, scale: np.ndarray | None = None) -> np.ndarray:
        """dF/dX from the components' Jacobians (module docstring), a component without one
        differentiated alone by forward differences (``component_fd_jacobian``); exact and
        compiled when the block is composed."""
        if self.compiled is not None:
            self.njev += 1
            return self.compiled.jacobian(t, X)
        self.load(t, X)
        n, ny, nu = self.n, self._yoff[-1], self._uoff[-1]
        A = np.zeros((n, n))
        B = np.zeros((n, nu))
        C = np.zeros((ny, n))
        D = np.zeros((ny, nu))
        for k, (comp, sl) in enumerate(zip(self.comps, self.slices)):
            jac = comp.jacobian(t, comp.x, comp.u)
            if jac is None:
                jac = component_fd_jacobian(comp, t, None if scale is None else scale[sl])
            a, b, c, d = jac
            ys, us = slice(self._yoff[k], self._yoff[k + 1]), slice(self._uoff[k], self._uoff[k + 1])
            A[sl, sl], B[sl, us], C[ys, sl], D[ys, us] = a, b, c, d
        self.njev += 1
        dy = np.linalg.solve(np.eye(ny) - D @ self.L, C)
        return A + B @ (self.L @ dy)


def component_fd_jacobian(comp, t: float, x_scale: np.ndarray | None = None):
    """(A, B, C, D) of one component by forward differences of its own f and g at its
    current (x, u): nx + nu evaluations of a single component, not of the whole block.
    Steps sqrt(eps) max(|v|, scale) (x: ``state_nominal``; u: the input's declared ``nominal``,
    else 1e-6 max(|u|, 1), which for a 0 Pa pressure is a 1.5e-14 Pa step, lost in round-off)."""
    x, u = np.asarray(comp.x, float).copy(), np.asarray(comp.u, float).copy()
    f0, g0 = comp.derivatives(t, x, u), comp.outputs(t, x, u)
    nx, nu = len(x), len(u)
    A, B = np.zeros((nx, nx)), np.zeros((nx, nu))
    C, D = np.zeros((len(g0), nx)), np.zeros((len(g0), nu))
    sx = np.asarray(comp.state_nominal(), float) if x_scale is None else x_scale
    hx = np.sqrt(np.finfo(float).eps) * np.maximum(np.abs(x), sx)
    for j in range(nx):
        xp = x.copy()
        xp[j] += hx[j]
        h = xp[j] - x[j]
        A[:, j] = (comp.derivatives(t, xp, u) - f0) / h
        C[:, j] = (comp.outputs(t, xp, u) - g0) / h
    nominal = np.array([np.nan if v.nominal is None else v.nominal for v in comp.input_variables()])
    su = np.where(np.isnan(nominal), 1e-6 * np.maximum(np.abs(u), 1.0), nominal)
    hu = np.sqrt(np.finfo(float).eps) * np.maximum(np.abs(u), su)
    for j in range(nu):
        if not np.isfinite(u[j]):
            continue
        up = u.copy()
        up[j] += hu[j]
        h = up[j] - u[j]
        B[:, j] = (comp.derivatives(t, x, up) - f0) / h
        D[:, j] = (comp.outputs(t, x, up) - g0) / h
    comp.y[:] = g0
    return A, B, C, D

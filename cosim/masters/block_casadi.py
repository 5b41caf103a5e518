"""A ContinuousBlock whose components all give a CasADi form, composed into one compiled function.

Each block component k gives f_k(t, x_k, u_k) -> (dx_k/dt, y_k) (``casadi_form``).  Its inputs are
u_k = L_k y (connections inside the block, unit factors included) or an entry of the outside
vector P (outputs of discrete/co-simulation components and unconnected inputs, held between
events).  Outputs are composed in the same order as ``ContinuousBlock.load`` (state-only
components, then those with direct feedthrough in dependency order), so

    dX/dt = F(t, X, P),   J = dF/dX, F_t = dF/dt (exact, by CasADi's algorithmic differentiation),
    (Y, U) = G(t, X, P)   (every block output and input, to make the components consistent)

are four compiled functions evaluated through CasADi's zero-copy buffers (a call from Python
costs ~1 us plus the arithmetic; the plain ``Function.__call__`` costs ~0.2-0.5 ms in
conversions).  ``jit`` compiles them to machine code with the system C compiler (a few seconds
at set-up; ~5x faster evaluation than the SX virtual machine).  A block with an algebraic loop
or a component without a form is not composed (``compose`` returns None): the master then
uses the component-by-component numpy path.

J and F_t keep their structural sparsity (the compiled RODAS4 step factors W in J's block
triangular form, cosim.masters.compiled_rodas); F, J and Z go through CasADi's common-subexpression
elimination (``ca.cse``: the same operations, each done once).

A form with a fourth argument, f(t, x, u, d), takes the component's ``discrete_state()`` (a
mode that changes only at events, e.g. the cell transport's phase): d is appended to P and
read from the component at every ``set_outside`` (the master restarts the solver at events).

Components with state-event indicators may give them as CasADi too (``casadi_indicators``,
z(t, x, u[, d])); when all of them do, Z(t, X, P) is composed the same way and the compiled
RODAS4 library checks it after every step (cosim.masters.compiled_rodas ``rodas_run``).
"""
from __future__ import annotations

import tempfile

import casadi as ca
import numpy as np


class _Buffered:
    """A CasADi Function bound to numpy arrays for zero-copy evaluation."""

    def __init__(self, fun: ca.Function, args: list[np.ndarray]):
        self.buf, self.run = fun.buffer()
        self.args = args
        # a sparse output's buffer holds its nonzeros (column-major), a dense one the matrix
        self.res = [np.zeros(sp.shape, order="F") if sp.is_dense() else np.zeros(sp.nnz())
                    for sp in (fun.sparsity_out(i) for i in range(fun.n_out()))]
        for i, a in enumerate(args):
            self.buf.set_arg(i, memoryview(a))
        for i, r in enumerate(self.res):
            self.buf.set_res(i, memoryview(r.reshape(-1, order="F")))

    def __call__(self):
        self.run()
        return self.res


class CompiledBlock:
    """F, J and G of a ContinuousBlock (module docstring)."""

    def __init__(self, block, forms: list[ca.Function], jit: bool):
        self.block = block
        X, t = ca.SX.sym("X", block.n), ca.SX.sym("t")
        where = {id(c): k for k, c in enumerate(block.comps)}
        outside = []           # (component index, input index, source or None, output index, factor)
        linked = {}            # (k, i) -> (j, o, f) inside the block
        for k, (comp, links) in enumerate(zip(block.comps, block._links)):
            connected = set()
            for i, src, o, f in links:
                connected.add(i)
                j = where.get(id(src))
                if j is None:
                    outside.append((k, i, src, o, f))
                else:
                    linked[(k, i)] = (j, o, f)
            outside += [(k, i, None, 0, 1.0) for i in range(len(comp.u)) if i not in connected]
        self.outside = outside
        self.discrete = [k for k, f in enumerate(forms) if f.n_in() == 4]
        n_d = [len(block.comps[k].discrete_state()) for k in self.discrete]
        P = ca.SX.sym("P", len(outside) + sum(n_d))
        p_of = {(k, i): P[m] for m, (k, i, *_rest) in enumerate(outside)}
        d_of, m = {}, len(outside)
        for k, nd in zip(self.discrete, n_d):
            d_of[k], m = P[m:m + nd], m + nd

        def form(k, *args):
            return forms[k](*args, d_of[k]) if k in d_of else forms[k](*args)
        xs = [X[sl] for sl in block.slices]
        ys: list = [None] * len(block.comps)

        def inputs(k):
            comp = block.comps[k]
            u = []
            for i in range(len(comp.u)):
                if (k, i) in p_of:
                    u.append(p_of[(k, i)])
                else:
                    j, o, f = linked[(k, i)]
                    u.append(ys[j][o] * f if ys[j] is not None else 0.0)
            return ca.vertcat(*u) if u else ca.SX(0, 1)

        for k in block._state_only:
            ys[k] = form(k, t, xs[k], inputs(k))[1]
        for group, _loop in block._plan:
            k = block.names.index(group[0])
            ys[k] = form(k, t, xs[k], inputs(k))[1]
        us = [inputs(k) for k in range(len(block.comps))]
        dX = ca.vertcat(*[form(k, t, xs[k], us[k])[0] for k in range(len(block.comps))])
        # jit sources and objects in a fresh temporary directory (CasADi removes them with the
        # functions), not in the working directory
        opts = {"jit": True, "compiler": "shell",
                "jit_options": {"flags": ["-O2"], "directory": tempfile.mkdtemp(prefix="cosim_jit_") + "/"}} if jit else {}
        # ca.cse merges the subexpressions the components' forms build more than once (the
        # transport's two duct series share their depth terms): the same operations, done once.
        # J and F_t with their structural sparsity (the compiled step factors W in J's block
        # triangular form and leaves out a structurally zero F_t); ``jacobian`` and
        # ``time_derivative`` scatter the nonzeros into dense arrays
        dX = ca.cse(dX)
        self.F = ca.Function("block_F", [t, X, P], [dX], opts)
        self.J = ca.Function("block_J", [t, X, P], [ca.cse(ca.jacobian(dX, X))], opts)
        self.G = ca.Function("block_G", [t, X, P], [ca.vertcat(*ys), ca.vertcat(*us)], opts)
        self.Ft = ca.Function("block_Ft", [t, X, P], [ca.cse(ca.jacobian(dX, t))], opts)
        self._J_at = self.J.sparsity_out(0).get_triplet()
        self._Ft_rows = self.Ft.sparsity_out(0).get_triplet()[0]
        # the indicators Z(t, X, P) when every component with indicators gives them in CasADi
        zforms = {k: block.comps[k].casadi_indicators() for k in block._with_indicators}
        self.Z = None
        self.loop_in_c = all(f is not None for f in zforms.values())   # the compiled step loop may run to a bound
        if zforms and self.loop_in_c:
            z = [zforms[k](t, xs[k], us[k], d_of[k]) if k in d_of else zforms[k](t, xs[k], us[k]) for k in zforms]
            self.Z = ca.Function("block_Z", [t, X, P], [ca.cse(ca.densify(ca.vertcat(*z)))], opts)
        self._t, self._x, self._p = np.zeros(1), np.zeros(block.n), np.zeros(P.numel())
        self._F, self._J, self._G, self._Ft = (_Buffered(f, [self._t, self._x, self._p])
                                               for f in (self.F, self.J, self.G, self.Ft))
        self._Z = None if self.Z is None else _Buffered(self.Z, [self._t, self._x, self._p])
        self._yoff, self._uoff = block._yoff, block._uoff
        y, u = block._yoff, block._uoff
        self._parts = [(comp, sl, slice(int(y[k]), int(y[k + 1])), slice(int(u[k]), int(u[k + 1])))
                       for k, (comp, sl) in enumerate(zip(block.comps, block.slices))]
        self._uslices = [p[3] for p in self._parts]
        self._kernel = None

    def bind(self, kernel) -> None:
        """Evaluate F and G in C (``block_rhs`` / ``block_outputs`` of the compiled RODAS4 library,
        the same expressions as CasADi's virtual machine evaluates) and make every block
        component's ``y`` and ``u`` views of G's output buffers, so a ``load`` writes them in one
        call instead of a copy per component.  The states get one buffer too: a load copies X into
        it and hands each component its view, bound here once (no slice and no copy of X per
        load).  ``inputs`` evaluates G into separate buffers."""
        self._kernel = kernel
        ny, nu = int(self._yoff[-1]), int(self._uoff[-1])
        self._Yb, self._Ub, self._Ys, self._Us, self._Fb = (np.zeros(k) for k in (ny, nu, ny, nu, self.block.n))
        self._Xb = np.zeros(self.block.n)    # the loaded states, written only by ``load`` and ``load_states``
        self._views = []
        for comp, sl, ys, us in self._parts:
            y, u = self._Yb[ys], self._Ub[us]
            y[:], u[:] = comp.y, comp.u
            comp.y, comp.u = y, u
            self._views.append((comp, self._Xb[sl], y, u))
        self._load_args = [a.ctypes.data for a in (self._t, self._x, self._p, self._Yb, self._Ub)]
        self._in_args = [a.ctypes.data for a in (self._t, self._x, self._p, self._Ys, self._Us)]
        self._rhs_args = [a.ctypes.data for a in (self._t, self._x, self._p, self._Fb)]
        if kernel.indicators is not None:
            self._Zb = np.zeros(self.block.n_indicators)
            self._z_args = [a.ctypes.data for a in (self._t, self._x, self._p, self._Zb)]

    def _c(self, fn, args) -> None:
        if fn(*args):
            raise FloatingPointError("the compiled block failed to evaluate")

    def set_outside(self) -> None:
        """P from the current outputs of the outside sources (held inputs: their latched values;
        unconnected inputs: as set)."""
        comps, latched = self.block.comps, self.block.latched
        vals = [latched[(k, i)] if (k, i) in latched else src.y[o] * f if src is not None else comps[k].u[i]
                for k, i, src, o, f in self.outside]
        for k in self.discrete:
            vals.extend(comps[k].discrete_state())
        self._p[:] = vals

    def inputs(self, t: float, X: np.ndarray) -> np.ndarray:
        """Every block input at (t, X) (outside ones as last set), the components left as they are."""
        self._t[0] = t
        self._x[:] = X
        if self._kernel is not None:
            self._c(self._kernel.outputs, self._in_args)
            return self._Us
        return self._G()[1].ravel()

    def rhs(self, t: float, X: np.ndarray) -> np.ndarray:
        self._t[0] = t
        self._x[:] = X
        if self._kernel is not None:
            self._c(self._kernel.rhs, self._rhs_args)
            return self._Fb.copy()
        return self._F()[0].ravel().copy()

    def indicators(self, t: float, X: np.ndarray) -> np.ndarray:
        """The block's compiled indicators Z(t, X, P) (outside inputs as last set); needs ``Z``."""
        self._t[0] = t
        self._x[:] = X
        if self._kernel is not None and self._kernel.indicators is not None:
            self._c(self._kernel.indicators, self._z_args)
            return self._Zb.copy()
        return self._Z()[0].ravel().copy()

    def jacobian(self, t: float, X: np.ndarray) -> np.ndarray:
        self._t[0] = t
        self._x[:] = X
        out = np.zeros((self.block.n, self.block.n))
        out[self._J_at] = self._J()[0]
        return out

    def time_derivative(self, t: float, X: np.ndarray) -> np.ndarray:
        """dF/dt at (t, X) (a Rosenbrock step's non-autonomous term)."""
        self._t[0] = t
        self._x[:] = X
        out = np.zeros(self.block.n)
        out[self._Ft_rows] = self._Ft()[0]
        return out

    def load_outputs(self, t: float, X: np.ndarray) -> None:
        """Every block output and input at (t, X) into the bound ``y`` and ``u`` (needs ``bind``),
        the components' states and times left as they were: for a component outside the block
        that reads the outputs between master steps (``HybridMaster``'s sample reads)."""
        self._t[0] = t
        self._x[:] = X
        if self._kernel.outputs(*self._load_args):
            raise FloatingPointError("the compiled block failed to evaluate")

    def load_states(self, t: float, X: np.ndarray) -> None:
        """``load`` without re-binding ``y`` and ``u`` to the output buffers (needs ``bind``; they
        are bound unless a rollback's ``set_state`` replaced them): ``load_outputs``, then each
        component's x its view of the state buffer, X copied into it.  A component that keeps its
        state in attributes (an ``x`` property) takes it from the view in its setter."""
        self.load_outputs(t, X)
        self._Xb[:] = X
        for comp, x, _y, _u in self._views:
            comp.x, comp.t = x, t

    def load(self, t: float, X: np.ndarray) -> None:
        """Set every block component's state, outputs and inputs at (t, X)."""
        if self._kernel is not None:   # G in C into the bound y and u, X into the state buffer (``bind``)
            self.load_states(t, X)
            for comp, _x, y, u in self._views:
                comp.y, comp.u = y, u       # re-bound: a rollback's set_state replaces them
            return
        self._t[0] = t
        self._x[:] = X
        Y, U = self._G()
        Y, U = Y.ravel(), U.ravel()
        for comp, sl, ys, us in self._parts:
            comp.x = X[sl].copy()
            comp.t = t
            comp.y[:] = Y[ys]
            comp.u[:] = U[us]
            comp.du.fill(0.0)


def compose(block, jit: bool = False) -> CompiledBlock | None:
    """The compiled block, or None when a component has no CasADi form or the block has a loop."""
    if not block.comps or any(loop for _g, loop in block._plan):
        return None
    forms = [c.casadi_form() for c in block.comps]
    if any(f is None for f in forms):
        return None
    return CompiledBlock(block, forms, jit)

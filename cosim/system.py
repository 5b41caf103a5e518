"""A system of named component instances and connections (output -> input).

Graph analysis works on two graphs built from the connections:

* the *component graph* (A -> B when an output of A feeds an input of B) gives the
  Gauss-Seidel order (strongly connected components in topological order) and pruning
  (keep what is upstream of the requested outputs);
* the *feedthrough graph* over output variables (A.y -> B.z when A.y feeds an input of B
  on which B.z depends directly, FMI ModelStructure) exposes algebraic loops: a cycle means
  outputs at one instant depend on themselves.  Loops are reported, or solved by
  fixed-point or Newton iteration when the user allows it.
"""
from __future__ import annotations

import math
import operator
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from .component import Component, ComponentError
from .fmi_types import connection_conversion
from .units import UnitError, conversion

_outputs_of = operator.attrgetter("y")     # a component's output buffer (mapped in C: no Python frame per event)


class WiringError(ValueError):
    """A connection that names a missing variable, a wrong causality or units that do not match."""


class AlgebraicLoopError(RuntimeError):
    """Outputs that depend on themselves at one instant, with no loop solver allowed."""


@dataclass(frozen=True)
class Connection:
    source: str  # "component.output"
    target: str  # "component.input"

    @property
    def source_component(self) -> str:
        return self.source.split(".", 1)[0]

    @property
    def target_component(self) -> str:
        return self.target.split(".", 1)[0]


def _split(ref: str) -> tuple[str, str]:
    if "." not in ref:
        raise WiringError(f"'{ref}' is not of the form component.variable")
    return tuple(ref.split(".", 1))  # type: ignore[return-value]


def _strong_components(nodes: list[str], edges: list[tuple[str, str]]) -> list[list[str]]:
    """Strongly connected components in topological order (sources first)."""
    index = {n: i for i, n in enumerate(nodes)}
    n = len(nodes)
    rows = [index[a] for a, b in edges]
    cols = [index[b] for a, b in edges]
    graph = csr_matrix((np.ones(len(edges)), (rows, cols)), shape=(n, n))
    ncomp, labels = connected_components(graph, directed=True, connection="strong")
    groups = [[nodes[i] for i in range(n) if labels[i] == k] for k in range(ncomp)]
    # topological order of the condensation (Kahn), ties broken by declaration order
    succ = {k: set() for k in range(ncomp)}
    indeg = {k: 0 for k in range(ncomp)}
    for a, b in edges:
        ka, kb = labels[index[a]], labels[index[b]]
        if ka != kb and kb not in succ[ka]:
            succ[ka].add(kb)
            indeg[kb] += 1
    ready = sorted((k for k in range(ncomp) if indeg[k] == 0), key=lambda k: index[groups[k][0]])
    order = []
    while ready:
        k = ready.pop(0)
        order.append(groups[k])
        for m in sorted(succ[k], key=lambda m: index[groups[m][0]]):
            indeg[m] -= 1
            if indeg[m] == 0:
                ready.append(m)
        ready.sort(key=lambda m: index[groups[m][0]])
    return order


def upstream(connections: list[Connection], roots: set[str]) -> set[str]:
    """Names of the components on which the ``roots`` components depend (roots included)."""
    feeds: dict[str, set[str]] = {}
    for c in connections:
        feeds.setdefault(c.target_component, set()).add(c.source_component)
    keep, pending = set(roots), list(roots)
    while pending:
        for src in feeds.get(pending.pop(), ()):
            if src not in keep:
                keep.add(src)
                pending.append(src)
    return keep


class System:
    """Components and connections, with evaluation order and loop handling.

    ``loop_solver`` is ``None`` (algebraic loops are an error), ``"fixed_point"`` or
    ``"newton"`` (finite-difference Jacobian on the loop's torn variables).
    """

    def __init__(self, components: dict[str, Component], connections: list[Connection],
                 loop_solver: str | None = None, loop_tol: float = 1e-10, loop_max_iter: int = 50):
        self.components = dict(components)
        for key, comp in self.components.items():
            comp.name = key
        self.connections = list(connections)
        self.loop_solver, self.loop_tol, self.loop_max_iter = loop_solver, loop_tol, loop_max_iter
        self.conversions: dict[str, str] = {}  # target -> type conversion, e.g. "Integer -> Real"
        self._links = self._resolve_links()
        self._plain_links = {n: [(int(i), src, int(o), float(f)) for i, src, o, f in zip(*links)]
                             for n, links in self._links.items()}
        names = list(self.components)
        comp_edges = sorted({(c.source_component, c.target_component) for c in self.connections},
                            key=lambda e: (names.index(e[0]), names.index(e[1])))
        self.order = [n for group in _strong_components(names, comp_edges) for n in group]
        self.loops = self._algebraic_loops()
        if self.loops and loop_solver is None:
            raise AlgebraicLoopError(
                "algebraic loop through " + " -> ".join(self.loops[0])
                + " (allow master.loop_solver: fixed_point or newton)")
        in_loop = {ref.split(".", 1)[0] for loop in self.loops for ref in loop}
        self.propagation_groups = [(g, len(g) > 1 or g[0] in in_loop) for g in self._propagation_groups()]
        self._refresh_plan = [(g, loop) for g, loop in self.propagation_groups
                              if loop or self.components[g[0]]._feedthrough]
        self._refresh_plans = {}     # skip set -> the plan without its groups (refresh_outputs)
        self._comp_list = list(self.components.values())
        sizes = [len(c.output_names()) for c in self._comp_list]
        self._y_offset = dict(zip(self.components, np.cumsum([0] + sizes[:-1]).tolist()))
        self._Y = np.zeros(sum(sizes))
        self.coupling_refs = sorted({(c.source_component, c.source.split(".", 1)[1]) for c in self.connections})
        self._coupling_index = np.array([self.output_index(c, v) for c, v in self.coupling_refs], dtype=int)

    # ---- construction -------------------------------------------------------------
    def _resolve_links(self):
        """Per target component: (input index, source component, output index, unit factor)."""
        links: dict[str, list[tuple[int, Component, int, float]]] = {n: [] for n in self.components}
        seen = {}
        for conn in self.connections:
            (sc, sv), (tc, tv) = _split(conn.source), _split(conn.target)
            for comp in (sc, tc):
                if comp not in self.components:
                    raise WiringError(f"connection {conn.source} -> {conn.target}: no component '{comp}'")
            src, dst = self.components[sc], self.components[tc]
            if sv not in src.output_names():
                raise WiringError(f"connection source '{conn.source}' is not an output of {type(src).__name__}")
            if tv not in dst.input_names():
                raise WiringError(f"connection target '{conn.target}' is not an input of {type(dst).__name__}")
            if conn.target in seen:
                raise WiringError(f"input '{conn.target}' is connected twice ({seen[conn.target]} and {conn.source})")
            seen[conn.target] = conn.source
            try:
                note = connection_conversion(src.variable(sv), dst.variable(tv),
                                             getattr(src, "enumeration_types", {}).get(sv),
                                             getattr(dst, "enumeration_types", {}).get(tv))
                # only Real carries a unit (FMI): the other types convert as plain numbers
                factor = conversion(src.variable(sv).unit, dst.variable(tv).unit) if note is None else 1.0
            except (TypeError, UnitError) as exc:
                raise WiringError(f"connection {conn.source} -> {conn.target}: {exc}") from None
            if note:
                self.conversions[conn.target] = note
            links[tc].append((dst.input_names().index(tv), src, src.output_names().index(sv), factor))
        return {n: (np.array([l[0] for l in ls], dtype=int), [l[1] for l in ls],
                    np.array([l[2] for l in ls], dtype=int), np.array([l[3] for l in ls]))
                for n, ls in links.items()}

    def _feedthrough_edges(self) -> tuple[list[str], list[tuple[str, str]]]:
        nodes, edges = [], []
        for name, comp in self.components.items():
            nodes += [f"{name}.{o}" for o in comp.output_names()]
        for conn in self.connections:
            (tc, tv) = _split(conn.target)
            for out, deps in self.components[tc].feedthrough().items():
                if tv in deps:
                    edges.append((conn.source, f"{tc}.{out}"))
        return nodes, edges

    def _algebraic_loops(self) -> list[list[str]]:
        nodes, edges = self._feedthrough_edges()
        if not nodes:
            return []
        self_loops = {a for a, b in edges if a == b}
        return [g for g in _strong_components(nodes, edges) if len(g) > 1 or g[0] in self_loops]

    def _propagation_groups(self) -> list[list[str]]:
        """Components in the order their outputs must be refreshed; a group > 1 is a loop."""
        names = list(self.components)
        edges = set()
        for conn in self.connections:
            tc, tv = _split(conn.target)
            if any(tv in deps for deps in self.components[tc].feedthrough().values()):
                edges.add((conn.source_component, tc))
        return _strong_components(names, sorted(edges))

    # ---- signals ----------------------------------------------------------------------
    def gather_inputs(self, name: str, into: np.ndarray | None = None) -> np.ndarray:
        """The input vector of ``name`` from its sources' current outputs (units converted), in a
        copy of its inputs or written into ``into``."""
        u = self.components[name].u.copy() if into is None else into
        for i, src, o, f in self._plain_links[name]:  # python scalars: no numpy scalar boxing
            u[i] = src.y[o] * f
        return u

    def feed_inputs(self, name: str) -> None:
        """``set_input_vector(gather_inputs(name))`` without the copy: the connected inputs written
        in place from their sources (the same values), then set as the component's inputs."""
        comp = self.components[name]
        comp.set_input_vector(self.gather_inputs(name, into=comp.u))

    def output_index(self, name: str, var: str) -> int:
        """Where output ``var`` of component ``name`` is in :meth:`output_vector`."""
        return self._y_offset[name] + self.components[name].output_names().index(var)

    def output_vector(self) -> np.ndarray:
        """Every component's outputs in one preallocated buffer (component order; overwritten by
        the next call): one copy per event for the finite check, the oscillation watch and the
        recorder, each of which takes its entries by one fancy index."""
        return np.concatenate(list(map(_outputs_of, self._comp_list)), out=self._Y)

    def coupling_values(self) -> np.ndarray:
        """The current values of every connected output, in the order of ``coupling_refs``."""
        return self.output_vector()[self._coupling_index]

    def links(self, name: str) -> list[tuple[int, Component, int, float]]:
        """(input index, source component, source output index, unit factor) per connected input."""
        return self._plain_links[name]

    def sources_of(self, name: str) -> list[Component]:
        return self._links[name][1]

    def input_indices(self, name: str) -> np.ndarray:
        return self._links[name][0]

    def refresh_outputs(self, skip: frozenset = frozenset()) -> None:
        """Recompute direct-feedthrough outputs in dependency order (loops iterated), except the
        groups holding a component named in ``skip`` (kept consistent by their owner)."""
        comps = self.components
        plan = self._refresh_plans.get(skip)
        if plan is None:
            plan = self._refresh_plans[skip] = [(g, loop) for g, loop in self._refresh_plan if skip.isdisjoint(g)]
        for group, is_loop in plan:
            if is_loop:
                self._solve_loop(group)
            else:
                comps[group[0]].set_input_vector(self.gather_inputs(group[0]))

    def propagate(self) -> None:
        """Refresh direct-feedthrough outputs, then set every input from the final outputs."""
        self.refresh_outputs()
        for name, comp in self.components.items():
            u = self.gather_inputs(name)
            if not np.array_equal(u, comp.u):
                comp.set_input_vector(u)

    def _loop_inputs(self, group) -> np.ndarray:
        """The group's connected inputs, gathered from the current outputs and concatenated."""
        return np.concatenate([self.gather_inputs(n)[self._links[n][0]] for n in group])

    def _loop_residual(self, group, v):
        """Set the group's connected inputs to ``v``; return what the outputs then give, minus v."""
        pos = 0
        for name in group:
            comp, idx = self.components[name], self._links[name][0]
            u = comp.u.copy()
            u[idx] = v[pos:pos + len(idx)]
            comp.set_input_vector(u)
            pos += len(idx)
        return self._loop_inputs(group) - v

    def _solve_loop(self, group: list[str]) -> None:
        v = self._loop_inputs(group)
        for _ in range(self.loop_max_iter):
            r = self._loop_residual(group, v)
            scale = 1.0 + np.abs(v)
            if np.max(np.abs(r) / scale) < self.loop_tol:
                return
            if self.loop_solver == "newton":
                eps = 1e-7 * scale
                J = np.empty((len(v), len(v)))
                for j in range(len(v)):
                    dv = np.zeros_like(v)
                    dv[j] = eps[j]
                    J[:, j] = (self._loop_residual(group, v + dv) - r) / eps[j]
                v = v - np.linalg.solve(J, r)
            else:
                v = v + r
        raise ComponentError(group[0], f"algebraic loop {group} did not converge in "
                             f"{self.loop_max_iter} {self.loop_solver} iterations")

    # ---- rollback ---------------------------------------------------------------------
    def check_rollback(self, master: str) -> None:
        for name, comp in self.components.items():
            if not comp.can_rollback:
                raise ComponentError(name, f"cannot roll back its state, which the {master} master needs")

    def get_state(self) -> dict:
        return {n: c.get_state() for n, c in self.components.items()}

    def set_state(self, state: dict) -> None:
        for n, s in state.items():
            self.components[n].set_state(s)

    def check_finite(self, t: float, outputs: np.ndarray | None = None) -> None:
        """Raise, naming the component and variable, when an output is NaN or infinite (one sum
        over every output: NaN and inf propagate into it; a non-finite sum, also one that
        overflows, is checked component by component).  ``outputs``: ``output_vector()`` if
        already taken."""
        if math.isfinite((self.output_vector() if outputs is None else outputs).sum()):
            return
        for name, comp in self.components.items():
            if not math.isfinite(comp.y.sum()) and not np.all(np.isfinite(comp.y)):
                bad = comp.output_names()[int(np.argmin(np.isfinite(comp.y)))]
                raise ComponentError(name, f"output is not finite at t = {t:.6g} s "
                                     "(numerical instability: reduce the macro step)", bad)

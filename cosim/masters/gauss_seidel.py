"""Fixed-step Gauss-Seidel master: components step one after another.

The order is the topological order of the component graph (strongly connected parts in
declaration order).  A component whose source has already stepped receives that source's
new output: held at its t + h value (order 0), or interpolated linearly between t and t + h
(order 1); inputs from sources not yet stepped are held or extrapolated as in Jacobi.
Same global orders as Jacobi but smaller constants, and it is the sequential scheme of
Kübler & Schiehlen (2000), "Two methods of simulator coupling", Math. Comput. Model. Dyn. Syst. 6(2).
"""
from __future__ import annotations

import numpy as np

from .base import Master


def step_mean_first(system) -> list[str]:
    """``system.order`` with the source of every connected step-mean output
    (``Variable.mean_over_step``) moved before its consumers in the same loop: the consumer
    then integrates the mean over the step it takes (the exact swept volume), not over the
    one before.  An edge against the topological order can only lie inside a loop, so the
    move stays inside it."""
    order = list(system.order)
    for c in system.connections:
        src, var = c.source.split(".", 1)
        i, j = order.index(src), order.index(c.target_component)
        if j < i and system.components[src].variable(var).mean_over_step:
            order.insert(j, order.pop(i))
    return order


class GaussSeidelMaster(Master):
    name = "gauss_seidel"

    def __init__(self, system, step, extrapolation=0, order=None):
        super().__init__(system, step, extrapolation)
        self.order = list(order or system.order)

    def _advance(self, t, h):
        system = self.system
        start = {n: system.gather_inputs(n) for n in system.components}
        stepped = set()
        for name in self.order:
            comp = system.components[name]
            u = system.gather_inputs(name)
            du = self.input_derivative(name, t, start[name])
            if self.extrapolation == 1:
                fresh = np.zeros(len(u), dtype=bool)
                idx = system.input_indices(name)
                for k, src in enumerate(system.sources_of(name)):
                    fresh[idx[k]] = id(src) in stepped
                du = np.zeros(len(u)) if du is None else du
                du[fresh] = (u[fresh] - start[name][fresh]) / h
                u = np.where(fresh, start[name], u)
            comp.set_input_vector(u, du)
            self.step_component(name, t, h)
            stepped.add(id(comp))
        system.refresh_outputs()
        return h

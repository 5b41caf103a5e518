"""A/B in one process: state-event indicators evaluated from the compiled block's inputs
without loading every block component (B, the tree) against a full ``block.load`` per
evaluation and the unprecomputed load loop (A, commit 2ade1e4's code, restored by patching).
hold_and_ramp 12 s, ideal camera, the default master with jit; A B A B; outputs compared."""
import json
import sys

import numpy as np

from cosim.masters import block as B
from cosim.masters import block_casadi as BC
from components.studies.benchmarks import SCEN, run

new_ind, new_load = B.ContinuousBlock.indicators, BC.CompiledBlock.load


def old_ind(self, t, X):
    if not self.has_indicators:
        return np.zeros(0)
    self.load(t, X)
    z = [c.event_indicators(t, c.x, c.u) for c in self.comps]
    return np.concatenate(z) if z else np.zeros(0)


def old_load(self, t, X):
    self._t[0] = t
    self._x[:] = X
    Y, U = (r.ravel() for r in self._G())
    for k, (comp, sl) in enumerate(zip(self.block.comps, self.block.slices)):
        comp.x = X[sl].copy()
        comp.t = t
        comp.y[:] = Y[self._yoff[k]:self._yoff[k + 1]]
        comp.u[:] = U[self._uoff[k]:self._uoff[k + 1]]
        comp.du[:] = 0.0


dur = sys.argv[1] if len(sys.argv) > 1 else "12 s"
base = [f"duration={dur}", "components.camera.parameters.fidelity=ideal",
        "master={type: hybrid, step: 50 ms, tolerance: 1e-3, jit: true}"]
first = {}
for variant in "ABAB":
    B.ContinuousBlock.indicators, BC.CompiledBlock.load = (old_ind, old_load) if variant == "A" else (new_ind, new_load)
    w, arr, err, o = run(SCEN / "hold_and_ramp.yaml", base)
    same = None
    if variant in first:
        same = all(np.array_equal(arr[k], first[variant][k]) for k in arr)
    other = first.get("A" if variant == "B" else "B")
    identical_to_other = None if other is None else all(np.array_equal(arr[k], other[k]) for k in arr)
    first.setdefault(variant, arr)
    st = o.stats
    print(json.dumps({"variant": variant, "error": err, "sim_wall_s": o.summary["wall_time_s"], "sim_cpu_s": st["cpu_time_s"],
                      "master_steps": st["steps"], "solver_steps": st["solver_steps"],
                      "outputs_bit_identical_to_other_variant": identical_to_other}), flush=True)

"""Operation counts of the main job's compiled block: per component form (f_k: dx and y) and of the
block's F, J, F_t, G (CasADi SX instructions by operation kind), J's structural nonzeros, and the
cost of the dense LU of W at that size.  Built at set-up (no run), ideal camera.
python count_ops.py [OUT.json]"""
import collections
import json
import sys

import casadi as ca

import cosim.masters.hybrid as H
from cosim.run import prepare
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

OPS = {getattr(ca, k): k[3:].lower() for k in dir(ca) if k.startswith("OP_")}


def ops(f: ca.Function) -> dict:
    """Instruction counts by operation (no inputs/outputs/constants, which cost no arithmetic)."""
    f = f.expand() if not f.is_a("SXFunction") else f
    c = collections.Counter(OPS.get(f.instruction_id(k), "?") for k in range(f.n_instructions()))
    for k in ("input", "output", "const", "parameter"):
        c.pop(k, None)
    return dict(c.most_common())


spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", ["duration=0.1 s", "components.camera.parameters.fidelity=ideal"])
system, refs, pruned, master = prepare(spec)
assert isinstance(master, H.HybridMaster)
block = master.block
cb = block.compiled
out = {"n_states": block.n, "n_outside": int(cb._p.size), "components": {}}
for comp, sl in zip(block.comps, block.slices):
    f = comp.casadi_form()
    o = ops(f)
    out["components"][comp.name] = {"class": type(comp).__name__, "states": sl.stop - sl.start,
                                    "inputs": len(comp.u), "outputs": len(comp.y), "ops": sum(o.values()), "by_op": o}
for name in ("F", "J", "Ft", "G", "Z"):
    f = getattr(cb, name)
    if f is None:
        continue
    o = ops(f)
    out[name] = {"ops": sum(o.values()), "by_op": o, "nnz_out": f.sparsity_out(0).nnz()}
Jsp = ca.jacobian_sparsity(cb.F.sx_out(0), cb.F.sx_in(1)) if hasattr(ca, "jacobian_sparsity") else None
Xs, ts, Ps = ca.SX.sym("X", block.n), ca.SX.sym("t"), ca.SX.sym("P", cb._p.size)
dX = cb.F(ts, Xs, Ps)
out["J_structural_nnz"] = ca.jacobian(dX, Xs).nnz()
out["Ft_structural_nnz"] = ca.jacobian(dX, ts).nnz()
out["dense_LU_multiply_adds"] = int(sum((block.n - k - 1) ** 2 for k in range(block.n)))
print(json.dumps(out, indent=1))
if len(sys.argv) > 1:
    with open(sys.argv[1], "w") as fh:
        json.dump(out, fh, indent=1)

"""Cost of each component's CasADi form (dx/dt and outputs, f_k(t, x_k, u_k[, d_k])) compiled alone
(CodeGenerator, the kernel's flags) and timed in C at the component's state and inputs after T
seconds of the main job (ideal camera): instructions and ns per evaluation (minimum over ROUNDS
of REPS calls), beside the block's F and J.
python component_cost.py [T] [ROUNDS] [REPS] > OUT.json"""
import ctypes
import json
import os
import sys

import casadi as ca
import numpy as np

import cosim.masters.hybrid as H
from cosim.masters.compiled_rodas import FLAGS, shared_library
from cosim.run import prepare
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

T = float(sys.argv[1]) if len(sys.argv) > 1 else 6.0
rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 10
reps = int(sys.argv[3]) if len(sys.argv) > 3 else 2000
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={T} s", "components.camera.parameters.fidelity=ideal"])
system, refs, pruned, master = prepare(spec)
assert isinstance(master, H.HybridMaster)
master.run(T)
block, cb = master.block, master.block.compiled
block.load(master._rodas.t, master._rodas.y)
FTZ = os.environ.get("FTZ") == "1"
HARNESS = r"""
#include <time.h>
#include <xmmintrin.h>
static double now(void) { struct timespec ts; clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts); return ts.tv_sec * 1e9 + ts.tv_nsec; }
static casadi_real w_[%(sz_w)d]; static casadi_int iw_[%(sz_iw)d];
CASADI_SYMBOL_EXPORT double micro(int reps, const double **arg, double **res) {
  unsigned int csr = _mm_getcsr();
  if (%(ftz)d) _mm_setcsr(csr | 0x8040);     /* flush-to-zero and denormals-are-zero */
  double t0 = now();
  for (int r = 0; r < reps; r++) %(name)s(arg, res, iw_, w_, 0);
  double dt = (now() - t0) / reps;
  _mm_setcsr(csr);
  return dt;
}
"""


def timed(f: ca.Function, args: list) -> float:
    cg = ca.CodeGenerator("cost", {"with_header": False, "casadi_real": "double"})
    cg.add(f)
    src = cg.dump() + HARNESS % {"sz_w": max(f.sz_w(), 1), "sz_iw": max(f.sz_iw(), 1), "name": f.name(), "ftz": int(FTZ)}
    path, _ = shared_library(src, "micro", FLAGS)
    lib = ctypes.CDLL(str(path))
    lib.micro.restype, lib.micro.argtypes = ctypes.c_double, [ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p]
    ins = [np.ascontiguousarray(np.atleast_1d(np.asarray(a, float))) for a in args]
    outs = [np.zeros(max(f.sparsity_out(i).nnz(), 1)) for i in range(f.n_out())]
    argv = (ctypes.c_void_p * len(ins))(*[a.ctypes.data for a in ins])
    resv = (ctypes.c_void_p * len(outs))(*[o.ctypes.data for o in outs])
    return min(lib.micro(reps, argv, resv) for _ in range(rounds))


rows = {}
for comp in block.comps:
    f = comp.casadi_form()
    args = [comp.t, comp.x, comp.u] + ([comp.discrete_state()] if f.n_in() == 4 else [])
    rows[comp.name] = {"class": type(comp).__name__, "instructions": f.n_instructions(), "ns": round(timed(f, args), 1)}
t, X, p = master._rodas.t, master._rodas.y, cb._p
for name in ("F", "J"):
    f = getattr(cb, name)
    rows["block " + name] = {"instructions": f.n_instructions(), "ns": round(timed(f, [t, X, p]), 1)}
print(json.dumps({"T": T, "load": os.getloadavg()[0], "phase": block.comps[block.names.index("transport")].discrete_state()[0],
                  "costs": rows}, indent=1))

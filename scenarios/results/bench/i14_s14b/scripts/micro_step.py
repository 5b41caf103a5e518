"""The compiled RODAS4 step's pieces timed inside C (no ctypes per call): the kernel library's own
source (compiled_rodas.source, the same flags) plus a loop that calls one piece REPS times and
returns the CPU time per call (clock_gettime(CLOCK_PROCESS_CPUTIME_ID)), on the main job's block
at its state after T seconds (ideal camera).  Pieces: F (block_rhs), J (sparse dF/dX), W
assembled from J, the block LU of W, one solve, and one whole accepted rodas_step (h = 0.1 ms).
Minimum over ROUNDS, ns per call.
python micro_step.py [T] [ROUNDS] [REPS]"""
import ctypes
import json
import os
import sys

import numpy as np

import cosim.masters.hybrid as H
from cosim.masters.compiled_rodas import FLAGS, block_triangular, shared_library, source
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
c, s = master.block.compiled, master._rodas

HARNESS = r"""
#include <time.h>
static double now(void) { struct timespec ts; clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts); return ts.tv_sec * 1e9 + ts.tv_nsec; }
/* ns per call of piece `which` at (t, y, p): 0 F, 1 J, 2 assemble W, 3 block LU (assembled each time,
   minus 2), 4 one solve, 5 a whole rodas_step (io as given), 6 the indicators Z */
CASADI_SYMBOL_EXPORT double micro(int which, int reps, double t, const double *y, const double *p, const double *f0,
                                  const double *atol, double *io) {
  double out[N], y_new[N], f_new[N], h = io[2], t0;
  rodas_eval(%(jac)s, t, y, p, J_);
  rodas_assemble(1.0 / (GAMMA * h)); rodas_lu();
  t0 = now();
  for (int r = 0; r < reps; r++) {
    switch (which) {
      case 0: rodas_eval(%(rhs)s, t, y, p, out); break;
      case 1: rodas_eval(%(jac)s, t, y, p, J_); break;
      case 2: rodas_assemble(1.0 / (GAMMA * h)); break;
      case 3: rodas_assemble(1.0 / (GAMMA * h)); rodas_lu(); break;
      case 4: for (int i = 0; i < N; i++) out[i] = f0[i]; rodas_solve(out); break;
      case 5: io[0] = t; io[1] = t + 1.0; io[2] = h; io[3] = 0.0; rodas_step(p, y, f0, atol, y_new, f_new, io); break;
      case 6: rodas_eval(%(z)s, t, y, p, out); break;
    }
  }
  return (now() - t0) / reps;
}
"""
src = source(c.F, c.J, c.Ft, c.G, c.Z)
src += HARNESS % {"jac": c.J.name(), "rhs": c.F.name(), "z": c.Z.name()}
path, _ = shared_library(src, "micro", FLAGS)
lib = ctypes.CDLL(str(path))
lib.micro.restype = ctypes.c_double
lib.micro.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_double] + [ctypes.c_void_p] * 5
y, f0, p, atol, io = s.y.copy(), s.f.copy(), c._p.copy(), s.atol * np.ones(len(s.y)), np.zeros(16)
io[4] = s.rtol
names = ["F", "J (sparse)", "assemble W", "block LU (with assembly)", "one solve", "rodas_step (h 0.1 ms)",
         "Z (indicators, after every accepted step)"]
best = {}
for _ in range(rounds):
    for k, name in enumerate(names):
        io[2] = 1e-4
        best[name] = min(best.get(name, 1e18), lib.micro(k, reps, s.t, y.ctypes.data, p.ctypes.data, f0.ctypes.data,
                                                         atol.ctypes.data, io.ctypes.data))
bt = block_triangular(c.J.sparsity_out(0))
print(json.dumps({"T": T, "n": len(y), "load": os.getloadavg()[0], "nnz_J": c.J.sparsity_out(0).nnz(),
                  "blocks": bt["nb"], "largest_block": int(max(np.diff(bt["blk"]))), "off_block_entries": len(bt["off"]),
                  "F_instructions": c.F.n_instructions(), "J_instructions": c.J.n_instructions(),
                  "step_rejected": bool(io[7]), "ns_per_call": {k: round(v, 1) for k, v in best.items()}}))

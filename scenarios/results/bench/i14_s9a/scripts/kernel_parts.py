"""Cost of the compiled kernel's parts on the main job's block (45 states), in C through ctypes:
block_F, block_J and the whole rodas_step (one accepted step from the state at 2 s), 2000 calls
each, interleaved; and the Jacobian's sparsity.  python kernel_parts.py ROUNDS"""
import ctypes
import json
import os
import sys
import time

import numpy as np

from components.studies.benchmarks import SCEN
from cosim.masters.compiled_rodas import CompiledRodas, kernel_for
from cosim.run import prepare
from cosim.scenario import read_scenario

spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", ["components.camera.parameters.fidelity=ideal",
                                                        "master={type: hybrid, step: 50 ms, tolerance: 1e-3, method: Rodas}"])
master = prepare(spec)[3]
T0 = 2.0
master.run(T0)
block, c = master.block, master.block.compiled
kernel = kernel_for(c.F, c.J, c.Ft)
lib = kernel.lib
X = master._X.copy()
J = c.jacobian(T0, X)
print(json.dumps({"n": block.n, "jacobian_nonzeros": int(np.count_nonzero(J)), "dense_entries": c.J.sparsity_out(0).nnz()}))
P = ctypes.POINTER(ctypes.c_double)
t = np.array([T0])
out_F, out_J, w = np.zeros(block.n), np.zeros(block.n * block.n), np.zeros(max(c.F.sz_w(), c.J.sz_w()) + 10)
iw = (ctypes.c_longlong * 8)()


def caller(name, out):
    fn = getattr(lib, name)
    arg = (P * 3)(t.ctypes.data_as(P), X.ctypes.data_as(P), c._p.ctypes.data_as(P))
    res = (P * 1)(out.ctypes.data_as(P))
    wp = w.ctypes.data_as(P)
    return lambda: fn(arg, res, iw, wp, 0)


s = CompiledRodas(kernel, block.rhs, T0, X, T0 + 1.0, c._p, rtol=master._solver.rtol, atol=master._solver.atol,
                  first_step=master._last_h)
f0, h0 = s.f, master._last_h


def step():
    s.t, s.y, s.f, s.h_abs, s._rejected = T0, X, f0, h0, False
    s._step_impl()


calls = {"block_F": caller("block_F", out_F), "block_J": caller("block_J", out_J), "rodas_step (with Python wrapper)": step}
reps = 2000
for r in range(int(sys.argv[1])):
    for name, fn in calls.items():
        t0 = time.perf_counter()
        for _ in range(reps):
            fn()
        print(json.dumps({"round": r, "call": name, "us": 1e6 * (time.perf_counter() - t0) / reps, "load": os.getloadavg()[0]}), flush=True)

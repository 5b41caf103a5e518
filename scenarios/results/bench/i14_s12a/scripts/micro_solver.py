"""The compiled RODAS4 step's pieces on the main job's block, warm, outside a run: one call of
the block's F (block_rhs), G (block_outputs) and Z (block_indicators) from the kernel library,
J and F_t from a library of their own built from the same CasADi functions (the kernel calls
them internally only), a 45 x 45 LU by scipy's getrf for scale, and one whole accepted
rodas_step (h = 0.1 ms), at the main job's state at T (default 6 s, holding).  process_time
minimum over ROUNDS x CALLS, us per call (ctypes call included).
python micro_solver.py [T] [ROUNDS] [CALLS]"""
import ctypes
import json
import os
import sys
import time

import casadi as ca
import numpy as np

import cosim.masters.hybrid as H
from cosim.masters.compiled_rodas import shared_library
from cosim.run import prepare
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

T = float(sys.argv[1]) if len(sys.argv) > 1 else 6.0
rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 20
calls = int(sys.argv[3]) if len(sys.argv) > 3 else 200
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={T} s", "components.camera.parameters.fidelity=ideal"])
system, refs, pruned, master = prepare(spec)
assert isinstance(master, H.HybridMaster)
master.run(T)
block, c, k = master.block, master.block.compiled, master._kernel
X = master._X.copy()


def best(fn):
    out = []
    for _ in range(rounds):
        c0 = time.process_time()
        for _ in range(calls):
            fn()
        out.append((time.process_time() - c0) / calls)
    return 1e6 * min(out)


# J and F_t alone in C: the same CasADi functions in a library of their own
cg = ca.CodeGenerator("jft", {"with_header": False, "casadi_real": "double"})
cg.add(c.J)
cg.add(c.Ft)
path, _ = shared_library(cg.dump(), "micro")
lib = ctypes.CDLL(str(path))
n, n_p = block.n, len(c._p)
t_arr, J_out, ft_out = np.array([master._rodas.t]), np.zeros((n, n)), np.zeros(n)
w = np.zeros(max(c.J.sz_w(), c.Ft.sz_w()) + 10)
iw = np.zeros(max(c.J.sz_iw(), c.Ft.sz_iw()) + 10, dtype=np.int64)
X_arr = X.copy()


def cfun(name, out):
    f = getattr(lib, name)
    f.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_int]
    args = (ctypes.c_void_p * 3)(t_arr.ctypes.data, X_arr.ctypes.data, c._p.ctypes.data)
    res = (ctypes.c_void_p * 1)(out.ctypes.data)
    return lambda: f(args, res, iw.ctypes.data, w.ctypes.data, 0)


s = master._rodas
rows = {"F (block_rhs)": best(lambda: k.rhs(*c._rhs_args)),
        "G (block_outputs)": best(lambda: k.outputs(*c._load_args)),
        "Z (block_indicators)": best(lambda: k.indicators(*c._z_args)),
        "J (dense dF/dX)": best(cfun("block_J", J_out)),
        "F_t": best(cfun("block_Ft", ft_out)),
        "LU, scipy getrf (Python call included)": best(lambda: __import__("scipy.linalg.lapack", fromlist=["x"]).dgetrf(J_out))}


def one_step():
    s._y[:] = X
    s._f0[:] = s.f
    io = s._io
    io[0], io[1], io[2], io[3] = s.t, s.t + 1.0, 1e-4, 0.0
    k.fn(*s._args)


rows["rodas_step (h 0.1 ms, no rejection)"] = best(one_step)
print(json.dumps({"T": T, "n": n, "n_p": n_p, "load": os.getloadavg()[0], "us_per_call": {a: round(b, 2) for a, b in rows.items()}}))

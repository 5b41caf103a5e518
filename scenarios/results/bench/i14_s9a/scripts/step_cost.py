"""Cost of one RODAS4 step of the main job's block (hold_and_ramp, ideal camera, from the state the master
reached at 2 s, with the step size it wanted there): the Python step (compiled block functions through CasADi buffers, LAPACK LU) against
compiled kernels given as .so files (e.g. built with different gcc -O levels), interleaved.
python step_cost.py ROUNDS LIB.so [LIB.so ...]"""
import json
import sys
import time
from pathlib import Path

import numpy as np

from components.studies.benchmarks import SCEN
from cosim.masters.compiled_rodas import CompiledRodas, Kernel
from cosim.masters.rodas import Rodas
from cosim.run import prepare
from cosim.scenario import read_scenario

spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", ["components.camera.parameters.fidelity=ideal",
                                                        "master={type: hybrid, step: 50 ms, tolerance: 1e-3, method: Rodas, compiled_step: false}"])
master = prepare(spec)[3]
T0 = 2.0
master.run(T0)
block, c = master.block, master.block.compiled
X, scale = master._X.copy(), np.maximum(master._scale, np.abs(master._X))
rtol = master._solver.rtol
atol = master._solver.atol
h0 = master._last_h


def python_solver():
    return Rodas(block.rhs, T0, X, T0 + 1.0, rtol=rtol, atol=atol, time_derivative=c.time_derivative,
                 jac=lambda t, y: block.jacobian(t, y, scale), first_step=h0)


kernels = {Path(p).name: Kernel(Path(p), block.n, 0.0) for p in sys.argv[2:]}
makers = {"python": python_solver}
for name, k in kernels.items():
    makers[name] = lambda k=k: CompiledRodas(k, block.rhs, T0, X, T0 + 1.0, c._p, rtol=rtol, atol=atol, first_step=h0)
reps = 200
for r in range(int(sys.argv[1])):
    for name, make in makers.items():
        s = make()
        f0 = s.f
        ys = []
        t0 = time.perf_counter()
        for _ in range(reps):
            s.t, s.y, s.f, s.h_abs, s._rejected = T0, X, f0, h0, False
            s._step_impl()
        dt = (time.perf_counter() - t0) / reps
        print(json.dumps({"round": r, "step": name, "us_per_step": 1e6 * dt, "h0": h0, "h": s.t - T0, "y_end_first": float(s.y[0])}), flush=True)

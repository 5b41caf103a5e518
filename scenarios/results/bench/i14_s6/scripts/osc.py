import time, numpy as np, sys
sys.path.insert(0, "tests")
from test_masters import oscillator, exact_solution, T_END
from cosim.masters import MASTERS
for tol in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6]:
    system = oscillator()
    m = MASTERS["adaptive"](system, 1e-3, 1, tolerance=tol, control="global")
    trace = []
    t0 = time.perf_counter()
    m.run(T_END, on_step=lambda t: trace.append((t, np.r_[system.components["m1"].x, system.components["m2"].x])))
    w = time.perf_counter() - t0
    t = np.array([r[0] for r in trace]); X = np.array([r[1] for r in trace]); ex = exact_solution(t)
    ratio = np.max(np.abs(X - ex) / np.max(np.abs(ex), axis=0)) / tol
    print(f"tol {tol:g}: ratio {ratio:.3g} steps {m.stats.steps} rejected {m.stats.rejected_steps} wall {w:.2f} s {m.stats.extra}", flush=True)

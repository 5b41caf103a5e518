"""Isolates why the adaptive master stops at t = 1e-7 s on bench_fluidic_valve: its error scale
atol + rtol max(|y|, max |y| so far) starts from outputs that are all ~0 at t = 0.  Given, as an
oracle, the reference run's max |y| of every controlled output as its initial nominal, does it run
and meet its tolerance?  python adaptive_oracle.py TOL"""
import sys, time
import numpy as np
from components.studies.benchmarks import FLUIDIC_SIGNALS, SCEN, errors, run
import cosim.masters.adaptive as A

tol = float(sys.argv[1])
base = ["duration=0.15 s", "summary={}", "outputs=null"]
_, ref, err, _ = run(SCEN / "bench_fluidic_valve.yaml", base + ["master={type: monolithic, step: 1 ms, rtol: 1e-8}"])
orig = A.AdaptiveMaster.initialize


def initialize(self, t0=0.0):
    orig(self, t0)
    peak = [np.max(np.abs(ref[f"{n}.{v}"])) if f"{n}.{v}" in ref else 0.0 for n, v in self.coupled]
    self._nominal = np.maximum(self._nominal, peak)


A.AdaptiveMaster.initialize = initialize
t = time.perf_counter()
wall, arr, err, out = run(SCEN / "bench_fluidic_valve.yaml", base + [
    "master={type: adaptive, step: 1 ms, tolerance: %g, base: gauss_seidel, control: global, min_step: 1e-7 s}" % tol])
e = max(errors(arr, ref, FLUIDIC_SIGNALS).values()) if not err else float("inf")
print(f"adaptive tol {tol:g} with oracle nominals: wall {wall:.2f} s, error {e:.3g}, steps {out.stats.get('steps')}, "
      f"rejected {out.stats.get('rejected_steps')} {err or ''}")

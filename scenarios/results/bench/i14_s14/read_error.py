"""Per exposure-midpoint read of the main job (Python event loop, block_events false): the step that
covers the read, the interpolant's transport x, y and a reference from the step's start by
Radau at rtol 1e-11 over [t_old, t_s] with the same right-hand side (inputs held as in the step).
python read_error.py SEED TOL OUT.jsonl (the 8 s run of read_error_seed1_1e-3.jsonl: SEED 1, TOL 1e-3)"""
import json, sys
import numpy as np
from scipy.integrate import solve_ivp
import cosim.masters.hybrid as H
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

seed, tol, out = sys.argv[1], sys.argv[2], sys.argv[3]
rows = []
orig = H.HybridMaster._read_samples

def patched(self, t_end, dense):
    reads = dict(self._reads)
    blk = self.block
    names = [c.name for c in blk.comps]
    k = names.index("transport")
    sl = blk.slices[k]
    for name in self._readers:
        ts = reads[name]
        while ts <= t_end:
            y = dense(ts)
            t0, t1 = dense.t_old, dense.t
            y0 = dense(t0)
            if ts > t0:
                ref = solve_ivp(blk.rhs, (t0, ts), y0, method="Radau", rtol=1e-11, atol=1e-16, jac=lambda t, X: blk.jacobian(t, X)).y[:, -1]
            else:
                ref = y0
            rows.append({"ts": ts, "t0": t0, "t1": t1, "x_i": float(y[sl][0]), "y_i": float(y[sl][1]),
                         "x_ref": float(ref[sl][0]), "y_ref": float(ref[sl][1]), "x_end": float(dense(t1)[sl][0]), "y_end": float(dense(t1)[sl][1])})
            ts = self.system.components[name].next_sample_time(ts + self.event_delta)
    return orig(self, t_end, dense)

H.HybridMaster._read_samples = patched
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"components.camera.parameters.seed={seed}", f"master.tolerance={tol}",
                                                       "master.block_events=false", "duration=8 s"])
res = run_scenario(spec, raw, progress=False, plots=False)
with open(out, "w") as f:
    for r in rows:
        f.write(json.dumps(r) + "\n")
print(json.dumps({k: v for k, v in res.summary.items() if k != "D_at_hold_levels"}, default=str))

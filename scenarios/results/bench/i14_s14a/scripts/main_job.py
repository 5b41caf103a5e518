"""One main-job run (hold_and_ramp, 16 s unless DURATION is given) in this process: prints one JSON
line with the summary, the sha256 of every recorded array (as i14_s9b/scripts/fingerprint.py), master
and solver steps, sample reads, simulation wall and CPU, and the load.
python main_job.py CAMERA SEED [OVERRIDE ...]   (overrides as `cosim run --set`, e.g.
master.sample_reads=false, master.tolerance=1e-4, duration=4 s); the code is the one on PYTHONPATH."""
import hashlib
import json
import os
import sys

import numpy as np

from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

camera, seed, overrides = sys.argv[1], sys.argv[2], sys.argv[3:]
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"components.camera.parameters.fidelity={camera}",
                                                       f"components.camera.parameters.seed={seed}", *overrides])
load = os.getloadavg()[0]
out = run_scenario(spec, raw, progress=False, plots=False)
h = hashlib.sha256()
for k in sorted(out.arrays):
    a = out.arrays[k]
    h.update(k.encode())
    h.update(np.ascontiguousarray(a.astype(float) if a.dtype != object else np.array([str(v) for v in a])).tobytes())
print(json.dumps({"camera": camera, "seed": seed, "overrides": overrides, "load": load, "sha256": h.hexdigest(),
                  "steps": out.stats["steps"], "solver_steps": out.stats.get("solver_steps"),
                  "sample_reads": out.stats.get("sample_reads"), "wall_s": out.summary["wall_time_s"],
                  "cpu_s": out.stats["cpu_time_s"],
                  "summary": {k: v for k, v in out.summary.items() if k != "wall_time_s"}}, default=str))

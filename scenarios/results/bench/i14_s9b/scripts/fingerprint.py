"""The main job's summary and a hash of every recorded array (hold_and_ramp, camera fidelity
argv[2], duration argv[1]): the framework must not change a number.  Prints one JSON line:
summary (without wall/CPU), sha256 of the recorded arrays, master steps, simulation wall and CPU."""
import hashlib
import json
import sys

import numpy as np

from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera = sys.argv[1], sys.argv[2]
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
out = run_scenario(spec, raw, progress=False, plots=False)
h = hashlib.sha256()
for k in sorted(out.arrays):
    a = out.arrays[k]
    h.update(k.encode())
    h.update(np.ascontiguousarray(a.astype(float) if a.dtype != object else np.array([str(v) for v in a])).tobytes())
summary = {k: v for k, v in out.summary.items() if k != "wall_time_s"}
print(json.dumps({"duration": dur, "camera": camera, "sha256": h.hexdigest(), "rows": len(out.arrays["time"]),
                  "steps": out.stats["steps"], "solver_steps": out.stats.get("solver_steps"),
                  "wall_s": out.summary["wall_time_s"], "cpu_s": out.stats["cpu_time_s"], "summary": summary}, default=str))

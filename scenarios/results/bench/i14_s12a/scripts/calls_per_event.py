"""The framework's work per master event as a count, which the machine's load does not move: over
the main job's simulation loop (cProfile), the calls of Python functions defined in cosim/ and the
calls those functions make into C (builtins, numpy, ctypes), per master event, with the functions
that make most of them.  python calls_per_event.py DURATION CAMERA [TOP]; the code on PYTHONPATH."""
import cProfile
import json
import os
import pstats
import sys

import cosim.run as R
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera = sys.argv[1], sys.argv[2]
top = int(sys.argv[3]) if len(sys.argv) > 3 else 15
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
stats = {}
orig = R._simulate


def profiled(*a, **k):
    pr = cProfile.Profile()
    pr.enable()
    try:
        return orig(*a, **k)
    finally:
        pr.disable()
        stats.update(pstats.Stats(pr).stats)


def framework(path: str) -> bool:
    return "/cosim/" in path and "/components/" not in path


R._simulate = profiled
out = run_scenario(spec, raw, progress=False, plots=False)
events = out.stats["steps"]
py, into_c, by = 0, 0, {}
for (f, line, fn), (cc, nc, tt, ct, callers) in stats.items():
    if framework(f):
        py += nc
        by[f"{f.split('/cosim/')[-1]}:{fn}"] = by.get(f"{f.split('/cosim/')[-1]}:{fn}", 0) + nc
    elif f == "~" or not f.endswith(".py"):       # a C function: count the calls from cosim/
        from_fw = sum(c[1] for (cf, _l, _n), c in callers.items() if framework(cf))
        into_c += from_fw
print(json.dumps({"code": os.environ.get("PYTHONPATH", "worktree"), "events": events,
                  "python_calls_per_event": round(py / events, 2), "c_calls_per_event": round(into_c / events, 2),
                  "top": {k: round(v / events, 2) for k, v in sorted(by.items(), key=lambda kv: -kv[1])[:top]}}))

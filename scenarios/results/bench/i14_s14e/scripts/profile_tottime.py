"""cProfile of the main job's simulation loop (hold_and_ramp, DURATION, CAMERA): every function's
exclusive time (tottime) and calls per master event, Python and C alike, the TOP largest.  cProfile
adds ~0.3-1 us per call, so the times rank the parts; the counts are exact.
python profile_tottime.py DURATION CAMERA [TOP] > OUT.json   (the code on PYTHONPATH or the installed one)"""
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
top = int(sys.argv[3]) if len(sys.argv) > 3 else 40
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


R._simulate = profiled
out = run_scenario(spec, raw, progress=False, plots=False)
events = out.stats["steps"]
rows = sorted(((tt, nc, f"{f.split('/site-packages/')[-1].split('/s14e')[-1]}:{line}:{fn}")
               for (f, line, fn), (cc, nc, tt, ct, callers) in stats.items()), reverse=True)[:top]
print(json.dumps({"code": os.environ.get("PYTHONPATH", "worktree"), "events": events, "load": os.getloadavg()[0],
                  "top_tottime_us_per_event": [[name, round(1e6 * tt / events, 2), round(nc / events, 2)]
                                               for tt, nc, name in rows]}, indent=0))

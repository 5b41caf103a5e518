"""Isolates why the rendered main job's summary moves with the CasADi hand-over indicator: the
code on PYTHONPATH (the base, with the numpy grid-search indicator) with only the hand-over
instant moved by DELTA seconds (Brent's root for an event after 3.7 s, the hand-over; the arrival
at 3.67 s untouched).  Prints the state_events.py JSON line.  The new indicator's hand-over is
2.8e-14 s later than the grid search's (both within Brent's xtol 1e-12 s).
python shifted_handover.py DURATION CAMERA DELTA"""
import json
import sys

import cosim.masters.block as B
import cosim.masters.hybrid as H
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera, delta = sys.argv[1], sys.argv[2], float(sys.argv[3])
events = []
brentq = H.brentq


def shifted(f, a, b, **kw):
    r = brentq(f, a, b, **kw)
    return r + delta if r > 3.7 else r


H.brentq = shifted
orig = B.ContinuousBlock.apply_state_events


def recorded(self, t, X, which):
    events.append((repr(float(t)), [int(i) for i in which.nonzero()[0]]))
    return orig(self, t, X, which)


B.ContinuousBlock.apply_state_events = recorded
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
out = run_scenario(spec, raw, progress=False, plots=False)
print(json.dumps({"events": events, "solver_steps": out.stats.get("solver_steps"), "steps": out.stats["steps"],
                  "summary": {k: v for k, v in out.summary.items() if k != "wall_time_s"}}, default=str))

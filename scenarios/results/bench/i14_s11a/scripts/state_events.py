"""The main job's state events (time, fired indicators) and its summary, for the code on
PYTHONPATH (snapshot.sh): hold_and_ramp, duration argv[1], camera fidelity argv[2].  One JSON
line: events with repr-exact times, solver steps, summary (without wall time).
python state_events.py DURATION CAMERA"""
import json
import sys

import cosim.masters.block as B
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera = sys.argv[1], sys.argv[2]
events = []
orig = B.ContinuousBlock.apply_state_events


def recorded(self, t, X, which):
    events.append((repr(float(t)), [int(i) for i in which.nonzero()[0]]))
    return orig(self, t, X, which)


B.ContinuousBlock.apply_state_events = recorded
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
out = run_scenario(spec, raw, progress=False, plots=False)
print(json.dumps({"events": events, "solver_steps": out.stats.get("solver_steps"), "steps": out.stats["steps"],
                  "summary": {k: v for k, v in out.summary.items() if k != "wall_time_s"}}, default=str))

"""The main job's simulation CPU split without a profiler: the solver's steps (OdeSolver.step,
right-hand sides and Jacobians inside), the state-event indicators, the camera's and the
controller's work are timed by process_time around each call; the framework is the rest of
the simulation's CPU (event loop, loads, gathers, checks, recording).  Per master step (event)
and per frame.  python time_parts.py DURATION CAMERA [ROUNDS]; run with the PYTHONPATH of the
code to measure (snapshot.sh)."""
import json
import os
import sys
import time

from scipy.integrate._ivp.base import OdeSolver

import cosim.masters.block as B
from components.camera.camera import Camera
from components.control.controller import TrackerController
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera = sys.argv[1], sys.argv[2]
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 1
acc = {}


def timed(cls, name, part):
    f = getattr(cls, name)
    clock = time.process_time

    def wrapper(*a, **k):
        c0 = clock()
        try:
            return f(*a, **k)
        finally:
            acc[part] = acc.get(part, 0.0) + clock() - c0
    setattr(cls, name, wrapper)


timed(OdeSolver, "step", "solver")
timed(B.ContinuousBlock, "indicators", "indicators")
timed(Camera, "_do_step", "camera")
timed(TrackerController, "sample", "controller")
for r in range(rounds):
    acc.clear()
    spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
    out = run_scenario(spec, raw, progress=False, plots=False)
    st = out.stats
    steps, frames, cpu = st["steps"], st["samples"]["camera"], st["cpu_time_s"]
    parts = dict(acc)
    parts["framework"] = cpu - sum(acc.values())
    print(json.dumps({"code": os.environ.get("PYTHONPATH", "worktree"), "round": r, "load": os.getloadavg()[0],
                      "sim_cpu_s": cpu, "master_steps": steps, "frames": frames,
                      "per_event_us": {k: round(1e6 * v / steps, 1) for k, v in parts.items()},
                      "per_frame_ms": {k: round(1e3 * v / frames, 3) for k, v in parts.items()}}), flush=True)

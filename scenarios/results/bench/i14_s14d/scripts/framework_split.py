"""The main job's framework split over the hybrid master's per-event methods, exclusive CPU (as
i14_s13c/scripts/time_parts.py: solver, camera, controller and indicators timed out; each listed
master method timed by process_time around its call, its timed callees subtracted).  The wrappers
add their own cost (~1 us per wrapped call) to the parts, so the sum exceeds an unwrapped run's.
python framework_split.py DURATION CAMERA   (the code on PYTHONPATH or the installed one)"""
import json
import os
import sys
import time

from scipy.integrate._ivp.base import OdeSolver

import cosim.masters.block as B
import cosim.masters.block_casadi as BC
import cosim.masters.compiled_rodas as CR
import cosim.masters.hybrid as H
import cosim.results as R
import cosim.masters.event_checks as EC
from components.camera.camera import Camera
from components.control.controller import TrackerController
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera = sys.argv[1], sys.argv[2]
acc, calls, stack = {}, {}, []


def timed(cls, name, part):
    f = getattr(cls, name, None)
    if f is None:
        return
    clock = time.process_time

    def wrapper(*a, **k):
        c0 = clock()
        stack.append(0.0)
        try:
            return f(*a, **k)
        finally:
            inner = stack.pop()
            dt = clock() - c0
            acc[part] = acc.get(part, 0.0) + dt - inner
            calls[part] = calls.get(part, 0) + 1
            if stack:
                stack[-1] += dt
    setattr(cls, name, wrapper)


timed(OdeSolver, "step", "solver")
for m in ("run_events", "run"):
    timed(CR.CompiledRodas, m, "solver")
timed(B.ContinuousBlock, "indicators", "indicators")
timed(Camera, "_do_step", "camera")
timed(TrackerController, "sample", "controller")
for m in ("_run_step", "_block_events", "_reads_of_call", "_read_at", "_advance", "_integrate", "_events",
          "_settle", "_step_done", "_table", "_settle_in_python"):
    timed(H.HybridMaster, m, "hybrid." + m)
timed(B.ContinuousBlock, "load", "block.load")
timed(B.ContinuousBlock, "latch", "block.latch")
timed(B.ContinuousBlock, "outside_inputs", "block.outside_inputs")
timed(BC.CompiledBlock, "load_states", "compiled.load_states")
timed(BC.CompiledBlock, "load_outputs", "compiled.load_outputs")
timed(EC.EventChecks, "__call__", "checks")
timed(R.Recorder, "__call__", "recorder")
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
out = run_scenario(spec, raw, progress=False, plots=False)
steps, cpu = out.stats["steps"], out.stats["cpu_time_s"]
rest = cpu - sum(acc.values())
print(json.dumps({"code": os.environ.get("PYTHONPATH", "worktree"), "load": os.getloadavg()[0], "sim_cpu_s": cpu,
                  "master_steps": steps, "unwrapped_rest_us_per_event": round(1e6 * rest / steps, 1),
                  "us_per_event": {k: round(1e6 * v / steps, 1) for k, v in sorted(acc.items(), key=lambda kv: -kv[1])},
                  "calls_per_event": {k: round(v / steps, 2) for k, v in calls.items()}}, indent=1))

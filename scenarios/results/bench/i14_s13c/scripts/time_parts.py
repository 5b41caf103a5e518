"""(i14_s10a/scripts/time_parts.py with the C event loop of s13-c, CompiledRodas.run_events, timed as the solver.)
The main job's simulation CPU split without a profiler (as i14_s9b/scripts/time_parts.py, with
exclusive times): the solver (OdeSolver.step, or CompiledRodas.run, the step loop in C: steps,
right-hand sides and Jacobians inside), the state-event indicators (also when called back from the
C loop: subtracted from the solver), the camera's and the controller's work, each timed by
process_time around its call; the framework is the rest of the simulation's CPU (event loop,
loads, gathers, checks, recording).  Per master step (event) and per frame.
python time_parts.py DURATION CAMERA [ROUNDS] [MASTER]; the code measured is the one on PYTHONPATH
(i14_s9b/scripts/snapshot.sh) or the installed one."""
import json
import os
import sys
import time

from scipy.integrate._ivp.base import OdeSolver

import cosim.masters.block as B
import cosim.masters.compiled_rodas as CR
from components.camera.camera import Camera
from components.control.controller import TrackerController
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera = sys.argv[1], sys.argv[2]
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 1
master = sys.argv[4] if len(sys.argv) > 4 else None
acc, stack = {}, []


def timed(cls, name, part):
    f = getattr(cls, name)
    clock = time.process_time

    def wrapper(*a, **k):
        c0 = clock()
        stack.append(0.0)          # time spent in timed parts below this call
        try:
            return f(*a, **k)
        finally:
            inner = stack.pop()
            dt = clock() - c0
            acc[part] = acc.get(part, 0.0) + dt - inner
            if stack:
                stack[-1] += dt
    setattr(cls, name, wrapper)


timed(OdeSolver, "step", "solver")
if hasattr(CR.CompiledRodas, "run_events"):     # the C event loop (s13-c): solver steps and the C bookkeeping of block events
    timed(CR.CompiledRodas, "run_events", "solver")
if hasattr(CR.CompiledRodas, "run"):
    timed(CR.CompiledRodas, "run", "solver")
timed(B.ContinuousBlock, "indicators", "indicators")
timed(Camera, "_do_step", "camera")
timed(TrackerController, "sample", "controller")
for r in range(rounds):
    acc.clear()
    over = [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"] + ([f"master={master}"] if master else [])
    spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", over)
    out = run_scenario(spec, raw, progress=False, plots=False)
    st = out.stats
    steps, frames, cpu = st["steps"], st["samples"]["camera"], st["cpu_time_s"]
    parts = dict(acc)
    parts["framework"] = cpu - sum(acc.values())
    print(json.dumps({"code": os.environ.get("PYTHONPATH", "worktree"), "round": r, "load": os.getloadavg()[0],
                      "sim_cpu_s": cpu, "sim_wall_s": out.summary["wall_time_s"],
                      "realtime_cpu": out.summary["device_time_s"] / cpu,
                      "realtime_wall": out.summary["device_time_s"] / out.summary["wall_time_s"],
                      "master_steps": steps, "solver_steps": st.get("solver_steps"), "frames": frames, "block_event_steps": st.get("block_event_steps"),
                      "per_event_us": {k: round(1e6 * v / steps, 1) for k, v in parts.items()},
                      "per_frame_ms": {k: round(1e3 * v / frames, 3) for k, v in parts.items()}}), flush=True)

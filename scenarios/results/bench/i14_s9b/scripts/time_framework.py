"""Where the main job's simulation CPU goes per event, without a profiler: process_time around
each call of the methods listed below, exclusive of the listed methods it calls (a stack of
timers; ~1 us of overhead per timed call).  The rest of the simulation's CPU is "other".
python time_framework.py DURATION CAMERA; PYTHONPATH selects the code (snapshot.sh)."""
import json
import os
import sys
import time

from scipy.integrate._ivp.base import OdeSolver

import cosim.masters.base as MB
import cosim.masters.block as B
import cosim.masters.hybrid as H
import cosim.results as RS
import cosim.system as S
from components.camera.camera import Camera
from components.control.controller import TrackerController
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera = sys.argv[1], sys.argv[2]
excl, calls, stack = {}, {}, []
clock = time.process_time
PHYSICS = {"solver", "indicators", "camera", "controller"}


def timed(cls, name, label=None):
    f = getattr(cls, name, None)
    if f is None:
        return
    label = label or f"{cls.__name__}.{name}"

    def wrapper(*a, **k):
        c0 = clock()
        stack.append(0.0)
        try:
            return f(*a, **k)
        finally:
            inner = stack.pop()
            dt = clock() - c0
            excl[label] = excl.get(label, 0.0) + dt - inner
            calls[label] = calls.get(label, 0) + 1
            if stack:
                stack[-1] += dt
    setattr(cls, name, wrapper)


timed(OdeSolver, "step", "solver")
timed(B.ContinuousBlock, "indicators", "indicators")
timed(Camera, "_do_step", "camera")
timed(TrackerController, "sample", "controller")
for name in ("propose", "_advance", "_integrate", "_events", "_settle", "_start", "_root", "_bound", "_due",
             "_refresh", "_cosim_step"):
    timed(H.HybridMaster, name)
for name in ("load", "apply_time_events", "latch", "next_latch", "outside_inputs"):
    timed(B.ContinuousBlock, name)
timed(S.System, "check_finite")
timed(S.System, "gather_inputs")
timed(MB.OscillationWatch, "check")
timed(MB.Master, "advance")
timed(MB.Master, "step_component")
timed(RS.Recorder, "__call__", "Recorder")
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
out = run_scenario(spec, raw, progress=False, plots=False)
st = out.stats
steps, cpu = st["steps"], st["cpu_time_s"]
other = cpu - sum(excl.values())
rows = sorted(excl.items(), key=lambda kv: -kv[1])
print(json.dumps({"code": os.environ.get("PYTHONPATH", "worktree"), "load": os.getloadavg()[0], "sim_cpu_s": cpu,
                  "master_steps": steps, "solver_steps": st.get("solver_steps"), "restarts": st.get("restarts"),
                  "framework_per_event_us": round(1e6 * (cpu - sum(excl.get(k, 0.0) for k in PHYSICS)) / steps, 1)}))
print("# us per master step (exclusive), calls per master step")
for k, v in rows:
    print(f"{1e6 * v / steps:9.1f} {calls[k] / steps:6.2f}  {k}{'   (physics)' if k in PHYSICS else ''}")
print(f"{1e6 * other / steps:9.1f}         other (the run loop, on_step, progress, untimed callees)")

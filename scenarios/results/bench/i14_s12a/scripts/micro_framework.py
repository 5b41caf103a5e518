"""Per-call CPU of the event loop's framework pieces at one state of the main job (hold_and_ramp,
ideal camera, after 2 s), min over 40 repeats of 50 calls timed by process_time (a repeat short
against a time slice: on the loaded machine i14_s9b's 7 x 300 calls by the wall clock were
descheduled inside every repeat), for the code on
PYTHONPATH (snapshot.sh).  A piece that takes its inputs as at an event: the block loaded at t,
nothing due, outside inputs unchanged.  Prints one JSON line, microseconds per call.
(i14_s11a/scripts/micro_framework.py with the compiled event checks of session 12 beside the
Python pair when the code has them.)"""
import json
import os
import time
import timeit

from cosim.results import Recorder
from cosim.run import prepare
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

spec, _ = read_scenario(SCEN / "hold_and_ramp.yaml", ["components.camera.parameters.fidelity=ideal", "duration=2 s"])
system, refs, _pruned, m = prepare(spec)
m.run(2.0)
t, X, block = 2.0, m._X.copy(), m.block
rec = Recorder(system, refs)
new = hasattr(block, "loads")


def per_call(f, n=50, repeat=40):
    return round(min(timeit.repeat(f, number=n, repeat=repeat, timer=time.process_time)) / n * 1e6, 2)


def settle():
    m._settle(t)


costs = {
    "block.load": per_call(lambda: block.load(t, X)),
    "block.load (outside held)": per_call(lambda: block.load(t, X, outside=False)) if new else None,
    "apply_time_events (as called at a block event)":
        per_call(lambda: block.apply_time_events(t, X, loaded=True)) if new else per_call(lambda: block.apply_time_events(t, X)),
    "propose": per_call(lambda: (setattr(m, "_bound_at", None), m.propose(t, 100.0))),   # a new load per event
    "check_finite": per_call(lambda: system.check_finite(t)),
    "watch.check": per_call(lambda: m._watch.check(t)),
    "recorder": per_call(lambda: rec(t)),
    "_settle (no change)": per_call(settle),
    "_events (none due)": per_call(lambda: m._events(t)),
    "latch": per_call(lambda: block.latch(t)),
    "next_latch": per_call(lambda: block.next_latch(t)),
    "outside_inputs": per_call(lambda: block.outside_inputs()),
    "indicators": per_call(lambda: block.indicators(t, X)),
    "_start (a restart)": per_call(lambda: m._start(t, X, t + 1e-3)),
    "output_vector": per_call(system.output_vector),
    "event checks (finite + watch, C)": per_call(lambda: m._checks(t, system.output_vector())) if hasattr(m, "_checks") else None,
}
print(json.dumps({"code": os.environ.get("PYTHONPATH", "worktree"), "load": os.getloadavg()[0], "us_per_call": costs}))

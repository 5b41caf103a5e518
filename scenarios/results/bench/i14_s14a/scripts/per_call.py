"""What the framework's calls of a frame cost, one at a time, on the main job's own objects (ideal
camera, the run stopped at 6 s while the cell is held): CPU per call (best of 5 x 20000 calls,
process_time), to set against the calls per event of i14_s12a/scripts/calls_per_event.py.  Calls
that change state are timed on values that leave it as it was (the same inputs set again, the
block loaded at the state it has).  Prints one JSON object {call: us}.
python per_call.py; the code on PYTHONPATH."""
import json
import os
import time

import numpy as np

from cosim.results import Recorder
from cosim.run import prepare
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", ["components.camera.parameters.fidelity=ideal", "duration=6 s"])
system, refs, pruned, master = prepare(spec)
recorder = Recorder(system, refs, 1)
master.run(6.0)
block, c, plan = master.block, master.block.compiled, master._plan
t, X = float(master.system.components["camera"].t), master._X.copy()
cam = system.components["camera"]
u_cam = system.gather_inputs("camera")
reads = [master._reads[n] for n in master._readers]
outside = block.outside_inputs()


def per_call(f, n=20000):
    best = np.inf
    for _ in range(5):
        c0 = time.process_time()
        for _ in range(n):
            f()
        best = min(best, (time.process_time() - c0) / n * 1e6)
    return round(best, 2)


calls = {
    "ctypes G (kernel.outputs)": lambda: c._kernel.outputs(*c._load_args),
    "CompiledBlock.load_outputs": lambda: c.load_outputs(t, X),
    "CompiledBlock.load_states": lambda: c.load_states(t, X),
    "ContinuousBlock.load (full)": lambda: block.load(t, X, outside=False),
    "CompiledBlock.set_outside": c.set_outside,
    "ContinuousBlock.outside_inputs": block.outside_inputs,
    "EventPlan.defers": lambda: plan.defers(outside, outside),
    "ContinuousBlock.latch": lambda: block.latch(t),
    "HybridMaster._table": lambda: master._table(t),
    "EventPlan.ev": lambda: plan.ev(master._table(t), reads),
    "HybridMaster._due": lambda: master._due("camera", t),
    "System.gather_inputs(camera)": lambda: system.gather_inputs("camera"),
    "Component.set_input_vector(camera)": lambda: cam.set_input_vector(u_cam),
    "Component.next_sample_time": lambda: cam.next_sample_time(t),
    "System.output_vector": system.output_vector,
    "EventChecks (finite + oscillation)": lambda: master._checks(t, system.output_vector()),
    "Recorder row (output_vector + index + append)": lambda: recorder(t),
    "p[:] = row[cut:] (a row's P)": lambda: c._p.__setitem__(slice(None), c._p),
    "empty Python call": lambda: None,
}
out = {name: per_call(f) for name, f in calls.items()}
out["load"] = os.getloadavg()[0]
print(json.dumps(out))

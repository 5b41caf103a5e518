"""cProfile of the main job's simulation loop (hold_and_ramp, ideal camera), split into parts:
the block's solver (scipy Radau's step, its right-hand sides and Jacobians inside), the
state-event indicators, the camera, the controller, and the rest (framework: the master's
event loop, loads, gathers, checks, recording).  Per master step (event) and per frame."""
import cProfile
import json
import pstats
import sys

import cosim.run as R
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, master = sys.argv[1], sys.argv[2]
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", "components.camera.parameters.fidelity=ideal",
                                                        "master=" + master])
result = {}
orig = R._simulate


def profiled(*a, **k):
    pr = cProfile.Profile()
    pr.enable()
    try:
        return orig(*a, **k)
    finally:
        pr.disable()
        st = pstats.Stats(pr).stats
        def cum(fragment, func):
            return sum(v[3] for (f, _l, fn), v in st.items() if fragment in f and fn == func)
        total = cum("cosim/run.py", "_simulate")
        parts = {"solver": cum("_ivp/base.py", "step"), "indicators": cum("masters/block.py", "indicators"),
                 "camera": cum("camera/camera.py", "_do_step"), "controller": cum("control/controller.py", "sample"),
                 "cosim_steps": cum("masters/hybrid.py", "_cosim_step")}
        parts["framework"] = total - sum(parts.values())
        result.update(total_s=total, parts_s=parts)


R._simulate = profiled
out = run_scenario(spec, raw, progress=False, plots=False)
st = out.stats
steps, frames = st["steps"], st["component_steps"].get("camera") or st["samples"].get("camera")
result.update(master=master, duration=dur, master_steps=steps, frames=frames, solver_steps=st.get("solver_steps"),
              per_master_step_ms={k: 1e3 * v / steps for k, v in result["parts_s"].items()},
              per_frame_ms={k: 1e3 * v / frames for k, v in result["parts_s"].items()})
print(json.dumps(result))

"""cProfile of the main job's simulation loop (hold_and_ramp, default master, camera fidelity
argv[2], duration argv[1]), split as i14_s7/scripts/profile_parts.py: the solver (OdeSolver.step,
right-hand sides and Jacobians inside), indicators, camera, controller, and the framework (the
rest: the event loop, loads, gathers, checks, recording).  Per master step (event) and per
frame; then the framework functions by own time (tottime) per event."""
import cProfile
import json
import pstats
import sys

import cosim.run as R
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera = sys.argv[1], sys.argv[2]
top = int(sys.argv[3]) if len(sys.argv) > 3 else 25
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
result, own = {}, []
orig = R._simulate
PHYSICS = ("_ivp/base.py:step", "masters/block.py:indicators", "camera/camera.py:_do_step",
           "control/controller.py:sample")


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
                 "camera": cum("camera/camera.py", "_do_step"), "controller": cum("control/controller.py", "sample")}
        parts["framework"] = total - sum(parts.values())
        result.update(total_s=total, parts_s=parts)
        # own time of everything not below a physics part: tottime minus the part spent under them is
        # not separable in cProfile, so list own times of functions in cosim/ and numpy/scipy callers
        for (f, line, fn), v in st.items():
            own.append((v[2], v[3], v[0], f"{f.split('site-packages/')[-1].split('i15/')[-1]}:{line}:{fn}"))


R._simulate = profiled
out = run_scenario(spec, raw, progress=False, plots=False)
st = out.stats
steps, frames = st["steps"], st["samples"].get("camera")
result.update(duration=dur, camera=camera, master_steps=steps, frames=frames, solver_steps=st.get("solver_steps"),
              restarts=st.get("restarts"),
              per_event_us={k: 1e6 * v / steps for k, v in result["parts_s"].items()},
              per_frame_ms={k: 1e3 * v / frames for k, v in result["parts_s"].items()})
print(json.dumps(result))
own.sort(reverse=True)
print(f"# top {top} by own time, us per master step: own, cumulative, calls per step, function")
for tot, cum_, n, name in own[:top]:
    print(f"{1e6 * tot / steps:8.1f} {1e6 * cum_ / steps:8.1f} {n / steps:7.2f}  {name}")
print(f"# the event loop's functions (cosim/) by cumulative time, us per master step")
for tot, cum_, n, name in sorted(((o[1], o[0], o[2], o[3]) for o in own if o[3].startswith("cosim/")), reverse=True)[:top]:
    print(f"{1e6 * tot / steps:8.1f} {1e6 * cum_ / steps:8.1f} {n / steps:7.2f}  {name}")

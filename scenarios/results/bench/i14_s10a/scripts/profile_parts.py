"""cProfile of the main job's simulation loop (hold_and_ramp, default master, camera fidelity
argv[2], duration argv[1]) split as i14_s9b/scripts/profile_framework.py: the solver
(OdeSolver.step or CompiledRodas.run, the step loop in C, minus the indicators it calls back),
indicators, camera, controller, and the framework (the rest: the event loop, loads, gathers,
checks, recording).  Per master step (event) and per frame; then the top functions by own time
per event.  python profile_parts.py DURATION CAMERA [TOP]; code from PYTHONPATH or installed."""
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

        def called_from(fragment, func, caller):   # cumulative time of func on calls from ``caller``
            return sum(c[3] for (f, _l, fn), v in st.items() if fragment in f and fn == func
                       for (cf, _cl, cfn), c in v[4].items() if cfn == caller)
        total = cum("cosim/run.py", "_simulate")
        called_back = called_from("masters/block.py", "indicators", "zfun")
        parts = {"solver": cum("_ivp/base.py", "step") + cum("masters/compiled_rodas.py", "run") - called_back,
                 "indicators": cum("masters/block.py", "indicators"),
                 "camera": cum("camera/camera.py", "_do_step"), "controller": cum("control/controller.py", "sample")}
        parts["framework"] = total - sum(parts.values())
        result.update(total_s=total, parts_s=parts)
        for (f, line, fn), v in st.items():
            own.append((v[2], v[3], v[0], f"{f.split('site-packages/')[-1].split('/tmp/')[-1]}:{line}:{fn}"))


R._simulate = profiled
out = run_scenario(spec, raw, progress=False, plots=False)
st = out.stats
steps, frames = st["steps"], st["samples"].get("camera")
result.update(duration=dur, camera=camera, master_steps=steps, frames=frames, solver_steps=st.get("solver_steps"),
              restarts=st.get("restarts"),
              per_event_us={k: 1e6 * v / steps for k, v in result["parts_s"].items()},
              shares={k: v / result["total_s"] for k, v in result["parts_s"].items()},
              per_frame_ms={k: 1e3 * v / frames for k, v in result["parts_s"].items()})
print(json.dumps(result))
own.sort(reverse=True)
print(f"# top {top} by own time, us per master step: own, cumulative, calls per step, function")
for tot, cum_, n, name in own[:top]:
    print(f"{1e6 * tot / steps:8.1f} {1e6 * cum_ / steps:8.1f} {n / steps:7.2f}  {name}")

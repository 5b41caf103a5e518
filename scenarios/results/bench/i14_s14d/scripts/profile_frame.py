"""cProfile of the main job's simulation (hold_and_ramp, seed 2): the functions of cosim/ and components/
by exclusive time (only inside HybridMaster.run), with call counts per master event.
python profile_frame.py DURATION CAMERA [N [FILTER]]   (FILTER: only names containing one of its comma-separated parts; the code on PYTHONPATH or the installed one; N rows, default 40)"""
import cProfile
import pstats
import sys

from cosim.masters.hybrid import HybridMaster
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera = sys.argv[1], sys.argv[2]
n = int(sys.argv[3]) if len(sys.argv) > 3 else 40
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
prof = cProfile.Profile()
run = HybridMaster.run


def profiled_run(self, *a, **k):      # the simulation only (no set-up, no yaml, no code generation)
    prof.enable()
    try:
        return run(self, *a, **k)
    finally:
        prof.disable()


HybridMaster.run = profiled_run
out = run_scenario(spec, raw, progress=False, plots=False)
steps = out.stats["steps"]
st = pstats.Stats(prof)
rows = []
for (fn, line, name), (cc, nc, tt, ct, callers) in st.stats.items():
    rows.append((tt, nc, ct, f"{fn.split('/')[-2]}/{fn.split('/')[-1]}:{line}({name})" if '/' in fn else name))
rows.sort(reverse=True)
print(f"master steps {steps}, sim cpu {out.stats['cpu_time_s']:.3f} s (under the profiler)")
print(f"{'tottime us/ev':>14} {'calls/ev':>9} {'cumtime us/ev':>14}  function")
only = sys.argv[4] if len(sys.argv) > 4 else ""
for tt, nc, ct, name in [r for r in rows if any(o in r[3] for o in only.split(","))][:n]:
    print(f"{1e6 * tt / steps:14.1f} {nc / steps:9.2f} {1e6 * ct / steps:14.1f}  {name}")

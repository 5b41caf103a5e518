"""cProfile of the main job's simulation loop (hold_and_ramp, camera fidelity argv[2], duration
argv[1]) dumped to argv[3] (pstats file) for caller/callee queries (``pstats.Stats(path)``);
code from PYTHONPATH or installed.  python profile_dump.py DURATION CAMERA OUT.prof"""
import cProfile
import sys

import cosim.run as R
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera, path = sys.argv[1], sys.argv[2], sys.argv[3]
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
orig = R._simulate


def profiled(*a, **k):
    pr = cProfile.Profile()
    pr.enable()
    try:
        return orig(*a, **k)
    finally:
        pr.disable()
        pr.dump_stats(path)


R._simulate = profiled
run_scenario(spec, raw, progress=False, plots=False)

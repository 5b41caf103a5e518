"""cProfile of the main job's simulation (hold_and_ramp) for a camera fidelity: the functions
of the camera and the controller, sorted by cumulative time, with the frame count.

    python profile_job.py DURATION FIDELITY [N_LINES]
"""
import cProfile
import pstats
import sys

import cosim.run as R
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, fidelity = sys.argv[1], sys.argv[2]
n_lines = int(sys.argv[3]) if len(sys.argv) > 3 else 45
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml",
                          [f"duration={dur}", f"components.camera.parameters.fidelity={fidelity}"])
orig = R._simulate
pr = cProfile.Profile()


def profiled(*a, **k):
    pr.enable()
    try:
        return orig(*a, **k)
    finally:
        pr.disable()


R._simulate = profiled
out = run_scenario(spec, raw, progress=False, plots=False)
st = out.stats
print("frames", st["component_steps"].get("camera") or st["samples"].get("camera"), "steps", st["steps"])
ps = pstats.Stats(pr)
ps.sort_stats("cumulative").print_stats(r"control/|camera/|design_plant|fluidics/chip", n_lines)

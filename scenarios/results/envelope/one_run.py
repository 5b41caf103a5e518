"""One envelope run (the overrides of `cosim envelope`) with its results kept (issue 16).

Usage: python one_run.py FPS E_PER_S GAIN_FACTOR RUN_DIR [--steps N] [--capture-eT X] [key=value ...]
(run from the repository root; GAIN_FACTOR = true / model plant gain; the other settings are
`cosim envelope`'s defaults).  Prints the run's summary outputs as JSON.
"""
import argparse
import json
from pathlib import Path

from components.control.envelope import OUTPUTS, Plan
from cosim.sweep import run_point

ap = argparse.ArgumentParser()
ap.add_argument("fps", type=float)
ap.add_argument("e", type=float)
ap.add_argument("factor", type=float)
ap.add_argument("run_dir")
ap.add_argument("--steps", type=int, default=3)
ap.add_argument("--capture-eT", type=float, default=0.3)
ap.add_argument("set", nargs="*")
a = ap.parse_args()
args = argparse.Namespace(set=a.set, bracket=None, steps=a.steps, step_hold=0.4, capture_eT=a.capture_eT, capture_budget=3.0,
                          hold=5.0, camera="render", junction_distance="1.5 mm")
scenario = "scenarios/hold_and_ramp.yaml"
ov = Plan(Path(scenario), args).overrides(a.fps, "lqg", a.e, a.factor)
print(json.dumps(run_point(scenario, ov, OUTPUTS + ["status_reason", "device_time_s"], a.run_dir), default=str))

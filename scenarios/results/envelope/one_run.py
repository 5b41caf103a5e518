"""One envelope run (the overrides of `cosim envelope`) with its results kept (issue 16).

Usage: python one_run.py FPS E_PER_S GAIN_FACTOR RUN_DIR [--steps N] [--capture-eT X]
[--capture-budget S] [--true-e] [--law LAW] [key=value ...] (run from the repository root; GAIN_FACTOR =
true / model plant gain; the other settings are `cosim envelope`'s defaults).  ``--true-e``:
an isolating run, the controller fed the chip's true strain rate (connection
chip.strain_rate -> controller.strain_rate, ``strain_rate_source: input``) instead of its
online estimate; the scenario is written to RUN_DIR_true_e.yaml with that one connection
added.  Prints the run's summary outputs as JSON.
"""
import argparse
import json
from pathlib import Path

import yaml

from components.control.envelope import OUTPUTS, Plan
from cosim.sweep import run_point

ap = argparse.ArgumentParser()
ap.add_argument("fps", type=float)
ap.add_argument("e", type=float)
ap.add_argument("factor", type=float)
ap.add_argument("run_dir")
ap.add_argument("--steps", type=int, default=3)
ap.add_argument("--capture-eT", type=float, default=0.3)
ap.add_argument("--capture-budget", type=float, default=3.0)
ap.add_argument("--true-e", action="store_true")
ap.add_argument("--law", default="lqg")
ap.add_argument("set", nargs="*")
a = ap.parse_intermixed_args()
args = argparse.Namespace(set=a.set, bracket=None, steps=a.steps, step_hold=0.4, capture_eT=a.capture_eT, capture_budget=a.capture_budget,
                          hold=5.0, camera="render", junction_distance="1.5 mm")
scenario = "scenarios/hold_and_ramp.yaml"
if a.true_e:
    doc = yaml.safe_load(Path(scenario).read_text())
    doc["connections"] = list(doc.get("connections") or []) + [["chip.strain_rate", "controller.strain_rate"]]
    doc["components"]["controller"]["parameters"]["strain_rate_source"] = "input"
    scenario = f"{a.run_dir.rstrip('/')}_true_e.yaml"
    Path(scenario).write_text(yaml.safe_dump(doc, sort_keys=False))
ov = Plan(Path(scenario), args).overrides(a.fps, a.law, a.e, a.factor)
print(json.dumps(run_point(scenario, ov, OUTPUTS + ["status_reason", "device_time_s"], a.run_dir), default=str))

"""The highest first-level strain rate the commissioning can bias the valves at (s11-d).

The commissioning (components.control.commissioning) sets the common valve command at which
the mean gap is the design gap ``parameters.valve_gap`` at the first hold level's flow; above
some flow the chamber pressure holds the membranes open wider than that gap even at
command_max, and the set-up refuses ("not reachable with the pressure of the operating
point").  Bisection in log e of a one-level scenario at FPS (the envelope's camera and
capture e T 0.1), relative width 1 %.

Usage (repository root): python scenarios/results/envelope/s11d_bias_reach.py FPS LO HI
"""
import argparse
import json
import math
from pathlib import Path

from components.control.envelope import Plan
from cosim.errors import ScenarioError
from cosim.scenario import read_scenario

ap = argparse.ArgumentParser()
ap.add_argument("fps", type=float)
ap.add_argument("lo", type=float)
ap.add_argument("hi", type=float)
a = ap.parse_args()
args = argparse.Namespace(set=[], bracket=None, steps=1, step_hold=0.4, capture_eT=0.1, capture_budget=3.0,
                          hold=5.0, camera="render", junction_distance="1.5 mm")
scen = Path("scenarios/hold_and_ramp.yaml")
plan = Plan(scen, args)


def reachable(e):
    try:
        _, raw = read_scenario(scen, plan.overrides(a.fps, "lqg", e, 1.0))
    except ScenarioError as exc:
        print(json.dumps(dict(first_level_e=e, reachable=False, reason=str(exc)[:120])), flush=True)
        return False
    bias = raw["components"]["controller"]["parameters"]["bias_command"]
    print(json.dumps(dict(first_level_e=e, reachable=True, bias_command=str(bias))), flush=True)
    return True


lo, hi = a.lo, a.hi
assert reachable(lo) and not reachable(hi)
while hi / lo > 1.01:
    mid = math.sqrt(lo * hi)
    lo, hi = (mid, hi) if reachable(mid) else (lo, mid)
print(json.dumps(dict(fps=a.fps, highest_reachable_first_level_e=lo, lowest_refused=hi)))

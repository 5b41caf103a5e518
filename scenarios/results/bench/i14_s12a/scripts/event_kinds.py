"""What each master event of the main job is: per hybrid master step, the discrete components
stepped (and idle), whether the block's outside inputs changed (a solver restart), whether a DAC
latch took a new value, a block time event (a pump micro-step), a state event, the solver steps
taken and the first step size after a restart.  Prints the counts of each kind and the
distribution of solver steps per event interval and writes one json row per event to OUT.
python event_kinds.py DURATION CAMERA OUT; the code is the one on PYTHONPATH or the installed one."""
import collections
import json
import sys

import numpy as np

import cosim.masters.hybrid as H
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera, out_path = sys.argv[1], sys.argv[2], sys.argv[3]
rows = []
orig_advance, orig_start = H.HybridMaster._advance, H.HybridMaster._start
first_h = []


def start(self, t, X, t_bound, keep_step=True):
    orig_start(self, t, X, t_bound, keep_step)
    first_h.append(float(self._solver.h_abs))


def advance(self, t, h):
    s0 = dict(self.samples)
    steps0, restarts0, loads0 = self.solver_steps, self.restarts, self.block.loads
    latched0 = dict(self.block.latched)
    n_h = len(first_h)
    taken = orig_advance(self, t, h)
    stepped = [n for n in self.samples if self.samples[n] != s0[n]]
    rows.append({"t": t, "h": taken, "proposed": h, "stepped": stepped,
                 "latch_changed": bool(latched0 != self.block.latched),
                 "solver_steps": self.solver_steps - steps0, "restarts": self.restarts - restarts0,
                 "loads": self.block.loads - loads0, "first_h": first_h[n_h:],
                 "state_event": bool(taken < h * (1 - 1e-12))})
    return taken


H.HybridMaster._advance, H.HybridMaster._start = advance, start
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
out = run_scenario(spec, raw, progress=False, plots=False)
with open(out_path, "w") as f:
    for r in rows:
        f.write(json.dumps(r) + "\n")
kinds = collections.Counter()
for r in rows:
    kinds[(tuple(r["stepped"]), r["latch_changed"], r["restarts"], r["state_event"])] += 1
print(f"{len(rows)} events, {sum(r['solver_steps'] for r in rows)} solver steps, "
      f"{sum(r['restarts'] for r in rows)} restarts, {sum(r['loads'] for r in rows)} loads")
print("(stepped, latch changed, restarts, state event): count")
for k, v in kinds.most_common():
    print(f"  {k}: {v}")
steps = np.array([r["solver_steps"] for r in rows])
print("solver steps per event: ", {int(k): int(v) for k, v in zip(*np.unique(steps, return_counts=True))})
after = [r["solver_steps"] for r, prev in zip(rows[1:], rows[:-1]) if prev["restarts"]]
print("solver steps in the interval after a restart: mean", np.mean(after), "else mean",
      np.mean([r["solver_steps"] for r, prev in zip(rows[1:], rows[:-1]) if not prev["restarts"]]))
fh = np.array([h for r in rows for h in r["first_h"]])
print("first step after a restart: quantiles 0/10/50/90/100 %:", np.quantile(fh, [0, .1, .5, .9, 1]).tolist())
print("interval length: quantiles", np.quantile([r["h"] for r in rows], [0, .1, .5, .9, 1]).tolist())

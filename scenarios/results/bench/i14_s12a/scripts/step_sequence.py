"""The RODAS4 step-size sequence of the main job around its events: the hybrid master with one
compiled step per call (``compiled_loop=False``: the same C step as the loop, so the same
steps) and every step's (t, h, rejected) recorded, with what ended the previous event interval
(a DAC latch that took a new value, a camera / controller frame, a block time event: a pump
micro-step).  Prints, per kind of previous event, the number of steps in the interval, the
first step and the rejections, and writes one json row per event interval to OUT.
python step_sequence.py DURATION CAMERA OUT"""
import collections
import json
import sys

import numpy as np

import cosim.masters.compiled_rodas as CR
import cosim.masters.hybrid as H
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera, out_path = sys.argv[1], sys.argv[2], sys.argv[3]
steps, rows = [], []
orig_step, orig_advance = CR.CompiledRodas._step_impl, H.HybridMaster._advance
rejections = [0]


def step_impl(self):
    t, h_try = self.t, self.h_abs
    ok = orig_step(self)
    steps.append((t, self.t - t, h_try, bool(self._rejected)))
    return ok


def advance(self, t, h):
    n0 = len(steps)
    latched0 = dict(self.block.latched)
    s0 = dict(self.samples)
    taken = orig_advance(self, t, h)
    block_event = t + taken >= self._block_event      # set by _integrate at this interval's start
    rows.append({"t": t, "h": taken, "steps": steps[n0:], "latch_changed": bool(latched0 != self.block.latched),
                 "frame": any(self.samples[n] != s0[n] for n in s0), "block_event": bool(block_event)})
    return taken


orig_init = H.HybridMaster.__init__


def init(self, *a, **k):
    orig_init(self, *a, **dict(k, compiled_loop=False))


CR.CompiledRodas._step_impl, H.HybridMaster._advance, H.HybridMaster.__init__ = step_impl, advance, init
over = [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"]
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", over)
out = run_scenario(spec, raw, progress=False, plots=False)
with open(out_path, "w") as f:
    for r in rows:
        f.write(json.dumps(r) + "\n")
by = collections.defaultdict(list)
for prev, r in zip(rows[:-1], rows[1:]):
    kind = "latch" if prev["latch_changed"] else "pump micro-step" if prev["block_event"] else \
        "frame" if prev["frame"] else "other"
    by[kind].append(r)
print(f"{len(rows)} events, {len(steps)} steps, rejected {sum(s[3] for s in steps)}")
for kind, rs in by.items():
    n = [len(r["steps"]) for r in rs]
    first = [r["steps"][0][1] for r in rs if r["steps"]]
    print(f"after {kind}: {len(rs)} intervals, steps mean {np.mean(n):.2f} (sum {sum(n)}), first step median "
          f"{np.median(first):.3g} s, interval median {np.median([r['h'] for r in rs]):.3g} s, "
          f"rejected steps {sum(s[3] for r in rs for s in r['steps'])}")

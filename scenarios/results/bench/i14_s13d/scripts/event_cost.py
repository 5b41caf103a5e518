"""The main job's cost per event kind and per level, one run: for every hybrid master step (the
interval from one event to the next) the solver steps, the rejected step attempts (from the F
count: 5 per attempt, 1 per accepted step's end, 1 per restart), the restarts and the CPU
(process_time) of the solver (CompiledRodas.run), the camera (Camera.sample), the controller
(TrackerController.sample) and the rest (framework), with the kind of event that *starts* the
interval (what happened at its left end: a camera frame, a DAC latch that took a new value, a
pump micro-step, a state event; several may coincide) and the controller's level there.
Writes one json row per interval to OUT and prints the totals per (kind, level).
python event_cost.py OUT [--set key=value ...]; the code is the one installed (or on PYTHONPATH)."""
import collections
import json
import os
import sys
import time

import numpy as np

import cosim.masters.hybrid as H
import cosim.masters.compiled_rodas as CR
from components.camera.camera import Camera
from components.control.controller import TrackerController
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

out_path, overrides = sys.argv[1], [a for a in sys.argv[2:] if a != "--set"]
clock = time.process_time
acc = collections.Counter()


def timed(cls, name, part):
    f = getattr(cls, name)

    def wrapper(*a, **k):
        c0 = clock()
        try:
            return f(*a, **k)
        finally:
            acc[part] += clock() - c0
    setattr(cls, name, wrapper)


timed(CR.CompiledRodas, "run", "solver")
timed(Camera, "sample", "camera")
timed(TrackerController, "sample", "controller")
rows = []
orig_advance = H.HybridMaster._advance
state = {"kind": ["start"]}


def advance(self, t, h):
    ctrl = self.system.components["controller"]
    level = ctrl.get_output("level")
    phase = ctrl.get_output("phase")
    s0, st0, r0, f0 = dict(self.samples), self.solver_steps, self.restarts, self.block.nfev
    lat0 = dict(self.block.latched)
    a0, c0 = dict(acc), clock()
    bound = self._bound(t) if self.block.comps else np.inf
    taken = orig_advance(self, t, h)
    cpu = clock() - c0
    parts = {k: acc[k] - a0.get(k, 0.0) for k in ("solver", "camera", "controller")}
    steps, restarts, nfev = self.solver_steps - st0, self.restarts - r0, self.block.nfev - f0
    row = {"t": t, "h": taken, "kind": state["kind"], "level": level, "phase": phase,
           "steps": steps, "restarts": restarts, "nfev": nfev,
           "rejected": (nfev - steps - restarts) / 5 - steps, "cpu": cpu, **parts}
    row["framework"] = cpu - sum(parts.values())
    rows.append(row)
    kind = []
    if self.samples.get("camera", 0) != s0.get("camera", 0):
        kind.append("frame")
    if lat0 != self.block.latched:
        kind.append("latch")
    if t + taken >= bound:
        kind.append("microstep")
    if taken < h * (1 - 1e-12) and t + taken < bound:
        kind.append("state")
    state["kind"] = kind or ["other"]
    return taken


H.HybridMaster._advance = advance
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", overrides)
out = run_scenario(spec, raw, progress=False, plots=False)
with open(out_path, "w") as f:
    f.write(json.dumps({"overrides": overrides, "load": os.getloadavg()[0], "cpu_s": out.stats["cpu_time_s"],
                        "summary": {k: v for k, v in out.summary.items() if isinstance(v, (int, float, str))}}) + "\n")
    for r in rows:
        f.write(json.dumps(r) + "\n")
tot = collections.defaultdict(collections.Counter)
for r in rows:
    key = ("+".join(r["kind"]), int(r["level"]))
    for k in ("steps", "rejected", "restarts", "cpu", "solver", "camera", "controller", "framework"):
        tot[key][k] += r[k]
    tot[key]["n"] += 1
print(f"{len(rows)} intervals, cpu {out.stats['cpu_time_s']:.3f} s, load {os.getloadavg()[0]:.1f}")
print("kind level: n steps rejected restarts | cpu solver camera controller framework [ms]")
for key in sorted(tot):
    c = tot[key]
    print(f"{key[0]:>16} {key[1]}: {c['n']:5d} {c['steps']:6d} {c['rejected']:7.0f} {c['restarts']:5d} | "
          + " ".join(f"{1e3 * c[k]:7.1f}" for k in ("cpu", "solver", "camera", "controller", "framework")))

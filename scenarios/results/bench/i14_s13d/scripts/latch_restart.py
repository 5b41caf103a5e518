"""One change isolated, in the master (s13-c's module, patched here only): the first RODAS4 step
after a restart caused by a change of the block's outside inputs (a DAC latch, a frame's new
command), kept from before the restart (the code's rule: ``min(last h, interval)``) against
``min(last h, K x the first accepted step after the previous such restart)``, that step
remembered only when it ended before the interval's end (else no memory).  Both variants take
the first step after such a restart in its own compiled call (``CompiledRodas.run(z, 1)``, the
rest of ``_run_solver`` as it is) so that its accepted size is known; the kept variant with that
split reproduces the unpatched run (checked: the summary and step counts below).  Per run: the
simulation CPU, solver steps, rejected attempts (from the F count), per level the rejected attempts
in the intervals after such restarts, the summary's cell keys and the largest distance of the
cell's path from the kept run's.  python latch_restart.py OUT ROUNDS CAMERA K"""
import collections
import json
import os
import sys

import numpy as np

import cosim.masters.hybrid as H
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

out_path, rounds, camera, K = sys.argv[1], int(sys.argv[2]), sys.argv[3], float(sys.argv[4])
variant = {"memory": False}
orig_settle, orig_start, orig_run = H.HybridMaster._settle, H.HybridMaster._start, H.HybridMaster._run_solver
tally = collections.Counter()


def settle(self, t):
    had = self._solver is not None
    orig_settle(self, t)
    if had and self._solver is None:
        self._input_restart = True


def start(self, t, X, t_bound, keep_step=True):
    cause = getattr(self, "_input_restart", False)
    if variant["memory"] and cause and keep_step and self._last_h is not None and getattr(self, "_h_mem", None):
        self._last_h = min(self._last_h, K * self._h_mem)
    orig_start(self, t, X, t_bound, keep_step)
    self._first_pending, self._input_restart = cause, False
    self._f_at_start = self.block.nfev


def run_solver(self):
    if not getattr(self, "_first_pending", False):
        return orig_run(self)
    self._first_pending = False
    s = self._solver
    f0 = self._f_at_start
    steps, changed = s.run(self._z, 1)
    self.solver_steps += steps
    self._last_h = s.h_abs
    if steps:
        # remembered only when the error control chose it (a step cut short by the interval's end says nothing)
        self._h_mem = s.t - s.t_old if s.t < s.t_bound else None
        level = int(self.system.components["controller"].get_output("level"))
        tally[(level, "rejected")] += (self.block.nfev - f0 - steps) / 5 - steps   # 5 F per attempt, 1 per end
        tally[(level, "restarts")] += 1
    if changed:
        self._dense = s.dense_output()
        self._z = s.z_old.copy()
        self._pending = self._root(s.t_old, s.t)
        if self._pending is None:
            self._z = self._z_next
    elif self.block.has_indicators:
        self._z = s.z.copy()


H.HybridMaster._settle, H.HybridMaster._start, H.HybridMaster._run_solver = settle, start, run_solver
ref = None
keys = ("capture_time_s", "levels_completed", "highest_strain_rate_held_per_s", "position_error_rms_um",
        "strain_rate_estimate_error_rel")
with open(out_path, "a") as fo:
    for r in range(rounds):
        for name in (("kept", "memory") if r % 2 == 0 else ("memory", "kept")):
            variant["memory"] = name == "memory"
            tally.clear()
            spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"components.camera.parameters.fidelity={camera}"])
            out = run_scenario(spec, raw, progress=False, plots=False)
            a, st = out.arrays, out.stats
            row = {"round": r, "variant": name, "K": K, "camera": camera, "load": os.getloadavg()[0],
                   "cpu_s": st["cpu_time_s"], "solver_steps": st["solver_steps"], "nfev": st["nfev"],
                   "rejected": (st["nfev"] - st["solver_steps"] - st["restarts"]) / 5 - st["solver_steps"],
                   "after_input_restarts": {f"level {lv}": {"restarts": tally[(lv, "restarts")],
                                                            "rejected_first_step": tally[(lv, "rejected")]}
                                            for lv in sorted({k[0] for k in tally})},
                   **{k: out.summary.get(k) for k in keys}}
            if name == "kept" and ref is None:
                ref = a
            elif ref is not None:
                t = ref["time"]
                row["max_path_diff_um"] = 1e6 * float(np.max(np.hypot(
                    np.interp(t, a["time"], a["transport.x"]) - ref["transport.x"],
                    np.interp(t, a["time"], a["transport.y"]) - ref["transport.y"])))
            fo.write(json.dumps(row) + "\n")
            fo.flush()
            print(json.dumps(row), flush=True)

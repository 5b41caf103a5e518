"""One change isolated: the first RODAS4 step after a block time event (a pump micro-step), kept
from before the event (the code's rule: the last accepted h) against Hairer's starting-step
estimate h0 = 0.01 |y|/|f| in the solver's norm (``Rodas._begin`` without ``first_step``), all
else equal.  Interleaved in one process, ROUNDS times; per variant: simulation CPU, solver steps,
rejected step attempts (from the F count: 5 per attempt, 1 per accepted step's end and 1 per
restart), and the cell's
path difference from the kept-step run (max |dx|, |dy| over the recorded events, interpolated on
the kept run's times).  python restart_step_ab.py DURATION CAMERA ROUNDS"""
import json
import os
import sys

import numpy as np

import cosim.masters.hybrid as H
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera, rounds = sys.argv[1], sys.argv[2], int(sys.argv[3])
orig_integrate = H.HybridMaster._integrate
variant = {"fresh": False}


def integrate(self, t, t_end):
    reached = orig_integrate(self, t, t_end)
    if variant["fresh"] and self._solver is None and self._pending is None and reached >= self._block_event:
        self._last_h = None      # the next start estimates its first step
    return reached


H.HybridMaster._integrate = integrate
ref = None
for r in range(rounds):
    for name in ("kept", "fresh"):
        variant["fresh"] = name == "fresh"
        spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
        out = run_scenario(spec, raw, progress=False, plots=False)
        a, st = out.arrays, out.stats
        row = {"round": r, "variant": name, "load": os.getloadavg()[0], "cpu_s": st["cpu_time_s"],
               "solver_steps": st["solver_steps"], "nfev": st["nfev"], "njev": st["njev"],
               "rejected_attempts": (st["nfev"] - st["solver_steps"] - st["restarts"]) / 5 - st["solver_steps"]}
        if name == "kept":
            ref = a
        else:
            t = ref["time"]
            row["max_dx_um"] = 1e6 * float(np.max(np.abs(np.interp(t, a["time"], a["transport.x"]) - ref["transport.x"])))
            row["max_dy_um"] = 1e6 * float(np.max(np.abs(np.interp(t, a["time"], a["transport.y"]) - ref["transport.y"])))
        print(json.dumps(row), flush=True)

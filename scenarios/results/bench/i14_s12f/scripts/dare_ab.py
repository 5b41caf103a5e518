"""The main job's DAREs: SciPy's solve_discrete_are against riccati.solve_dare on the problems the
controller solves in a replay of session 9's record.py recording (open loop, 781 frames).

The replay records every (Phi, Gamma, Q, R) that design_plant.lqr_gain_undelayed hands to the
solver; each is then solved by both, alternating A B A B over ROUNDS rounds, CPU time
(time.process_time) per round over all problems.  Prints one JSON line: the problem count and
sizes, whether every X is bitwise equal, the per-solve CPU of each round and the pair ratios.

    python dare_ab.py RECORDING.pkl ROUNDS
"""
import json
import os
import pickle
import statistics
import sys
import time

import numpy as np
from scipy.linalg import solve_discrete_are

from components.control import design_plant
from components.control.controller import TrackerController
from components.control.riccati import solve_dare

rec = pickle.load(open(sys.argv[1], "rb"))["controller"]
rounds = int(sys.argv[2])
problems = []


def recording(A, B, Q, R):
    problems.append(tuple(np.array(M) for M in (A, B, Q, R)))
    return solve_dare(A, B, Q, R)


design_plant.solve_dare = recording
comp = TrackerController(*rec["init"][0], **rec["init"][1])
for t_k, u, du, t in rec["frames"]:
    comp.t = t
    comp.du[:] = du
    comp.sample(t_k, u.copy())
design_plant.solve_dare = solve_dare

equal = all(np.array_equal(solve_dare(*p), solve_discrete_are(*p)) for p in problems)
rel = max(float(np.abs(solve_dare(*p) - solve_discrete_are(*p)).max() / np.abs(solve_discrete_are(*p)).max())
          for p in problems)
per = {"scipy": [], "solve_dare": []}
for r in range(rounds):
    order = [("scipy", solve_discrete_are), ("solve_dare", solve_dare)]
    for name, f in (order if r % 2 == 0 else order[::-1]):
        c0 = time.process_time()
        for p in problems:
            f(*p)
        per[name].append(1e3 * (time.process_time() - c0) / len(problems))
ratios = [b / a for a, b in zip(per["scipy"], per["solve_dare"])]
print(json.dumps({"problems": len(problems), "states": sorted({p[0].shape[0] for p in problems}),
                  "bitwise_equal": equal, "max_rel_diff_X": rel, "cpu_ms_per_solve": per,
                  "median_ms": {k: statistics.median(v) for k, v in per.items()},
                  "ratio_new_over_scipy": ratios, "median_ratio": statistics.median(ratios),
                  "load": os.getloadavg()}))

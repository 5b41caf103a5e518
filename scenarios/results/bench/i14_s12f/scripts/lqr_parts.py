"""Wall time (perf_counter) of lqr_gain_undelayed and of its zoh and DARE, per call, over one
replay of session 9's record.py recording (the main job's controller inputs, open loop).

    python lqr_parts.py RECORDING.pkl ROOT    # ROOT: the tree whose components is imported -> one JSON line
"""
import json
import os
import pickle
import sys
import time

sys.path.insert(0, sys.argv[2])
import components.control.controller as controller  # noqa: E402
import components.control.design_plant as design_plant  # noqa: E402

rec = pickle.load(open(sys.argv[1], "rb"))["controller"]
ms = {"lqr_gain_undelayed": [], "solve": [], "zoh": []}


def wrap(module, attr, key):
    f = getattr(module, attr)

    def timed(*a, **k):
        t0 = time.perf_counter()
        try:
            return f(*a, **k)
        finally:
            ms[key].append(1e3 * (time.perf_counter() - t0))
    setattr(module, attr, timed)


wrap(controller, "lqr_gain_undelayed", "lqr_gain_undelayed")
wrap(design_plant, "solve_dare" if hasattr(design_plant, "solve_dare") else "solve_discrete_are", "solve")
wrap(design_plant, "zoh", "zoh")
comp = controller.TrackerController(*rec["init"][0], **rec["init"][1])
for t_k, u, du, t in rec["frames"]:
    comp.t = t
    comp.du[:] = du
    comp.sample(t_k, u.copy())
ms = {k: v for k, v in ms.items()}
print(json.dumps({"root": sys.argv[2], "calls": {k: len(v) for k, v in ms.items()},
                  "ms_per_run": {k: sum(v) for k, v in ms.items()},
                  "median_ms_per_call": {k: sorted(v)[len(v) // 2] for k, v in ms.items()}, "load": os.getloadavg()}))

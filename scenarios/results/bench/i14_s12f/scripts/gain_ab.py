"""The plant-gain schedule per call: base (numpy.interp per coefficient) against the float
interpolant, on the tuned file's rows with the gap law, e over the main job's range; the two
trees' design_plant modules loaded side by side, calls alternated A B A B, CPU per call.
Asserts every G is bitwise equal.

    python gain_ab.py ROOT_A ROOT_B ROUNDS    # -> one JSON line
"""
import importlib.util
import json
import os
import statistics
import sys
import time

import numpy as np
import yaml

roots, rounds = sys.argv[1:3], int(sys.argv[3])


def module(root, name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(root, "components/control/design_plant.py"))
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    sys.path.insert(0, root)
    spec.loader.exec_module(mod)
    sys.path.remove(root)
    return mod


tuned = yaml.safe_load(open("scenarios/tuned/hold_and_ramp.yaml"))
rows, G0 = tuned["plant_gain_schedule"], tuned["design"]["plant_gain"]
rows = [dict(r, gap=r.get("gap", 10e-6), gap_exponent=r.get("gap_exponent", 1.5)) for r in rows]
gains = [module(r, f"dp{i}").gain_schedule(rows, G0) for i, r in enumerate(roots)]
rng = np.random.default_rng(2)
es, gaps = rng.uniform(3.0, 40.0, 2000).tolist(), rng.uniform(8e-6, 14e-6, 2000).tolist()
assert all(gains[0](e, h) == gains[1](e, h) for e, h in zip(es, gaps))
us = {"A": [], "B": []}
for r in range(rounds):
    for name, g in ((("A", gains[0]), ("B", gains[1])) if r % 2 == 0 else (("B", gains[1]), ("A", gains[0]))):
        c0 = time.process_time()
        for e, h in zip(es, gaps):
            g(e, h)
        us[name].append(1e6 * (time.process_time() - c0) / len(es))
print(json.dumps({"roots": roots, "bitwise_equal": True, "cpu_us_per_call": us,
                  "median_us": {k: statistics.median(v) for k, v in us.items()}, "load": os.getloadavg()}))

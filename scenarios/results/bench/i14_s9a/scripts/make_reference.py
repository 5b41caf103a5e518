"""The 1e-6 reference of hold_and_ramp (HR_REFERENCE), saved as npz for the A/B scripts of this
session: python make_reference.py DURATION CAMERA OUT.npz"""
import sys

import numpy as np

from components.studies.benchmarks import HR_REFERENCE, SCEN, run

dur, camera, path = sys.argv[1], sys.argv[2], sys.argv[3]
w, arr, err, o = run(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}",
                                                   HR_REFERENCE])
assert err is None, err
np.savez(path, **{k: np.asarray(v) for k, v in arr.items()})
print(path, w, o.summary.get("capture_time_s"), o.summary.get("loss_time_s"))

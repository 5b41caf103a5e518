"""Record the main job's per-frame inputs of the controller and the camera (their constructor
arguments, then (t_k, u, du, t) of every sample) for the open-loop replays of ab_replay.py.

    python record.py DURATION FIDELITY OUT.pkl
"""
import copy
import pickle
import sys

import numpy as np

from components.camera.camera import Camera
from components.control.controller import TrackerController
from components.studies.benchmarks import SCEN
from cosim.run import run_scenario
from cosim.scenario import read_scenario

dur, fidelity, out = sys.argv[1], sys.argv[2], sys.argv[3]
rec = {"controller": {"init": None, "frames": []}, "camera": {"init": None, "frames": []}}


def hook(cls, key):
    init, sample = cls.__init__, cls.sample

    def new_init(self, *a, **k):
        rec[key]["init"] = (copy.deepcopy(a), copy.deepcopy(k))
        init(self, *a, **k)

    def new_sample(self, t_k, u):
        rec[key]["frames"].append((t_k, np.array(u, float), self.du.copy(), self.t))
        return sample(self, t_k, u)
    cls.__init__, cls.sample = new_init, new_sample


hook(TrackerController, "controller")
hook(Camera, "camera")
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml",
                          [f"duration={dur}", f"components.camera.parameters.fidelity={fidelity}"])
res = run_scenario(spec, raw, progress=False, plots=False)
print("frames", len(rec["controller"]["frames"]), len(rec["camera"]["frames"]))
with open(out, "wb") as fh:
    pickle.dump(rec, fh)

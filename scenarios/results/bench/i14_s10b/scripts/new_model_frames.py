"""CPU of the tracker's step on the frames where the e estimate enters a new 1e-3 grid point of
ln e (new x and y models: eigenbasis and discretisations) and on the others, and of the law,
on record.py's recording.

    python new_model_frames.py ROOT RECORDING.pkl
ROOT: the tree whose `components` is imported (first on sys.path).
"""
import json
import os
import pickle
import sys
import time

import numpy as np

root, rec_path = sys.argv[1:3]
sys.path.insert(0, root)
from components.control.controller import TrackerController  # noqa: E402

rec = pickle.load(open(rec_path, "rb"))["controller"]
c = TrackerController(*rec["init"][0], **rec["init"][1])
tr = c.tracker
rows, law = [], []
step, law_fn = tr.step, c._law


def timed_step(*a):
    new = tr.kx is not None and tr.quantised(a[4]) not in tr._models
    c0 = time.process_time()
    r = step(*a)
    rows.append((time.process_time() - c0, new))
    return r


def timed_law(*a):
    c0 = time.process_time()
    r = law_fn(*a)
    law.append(time.process_time() - c0)
    return r


tr.step, c._law = timed_step, timed_law
for t_k, u, du, t in rec["frames"]:
    c.t = t
    c.du[:] = du
    c.sample(t_k, u.copy())
dt = np.array([r[0] for r in rows])
new = np.array([r[1] for r in rows])
print(json.dumps({"root": root, "frames": len(rows), "new_model_frames": int(new.sum()),
                  "tracker_step_us_mean": 1e6 * dt.mean(),
                  "tracker_step_us_median_new_model": 1e6 * float(np.median(dt[new])),
                  "tracker_step_us_median_other": 1e6 * float(np.median(dt[~new])),
                  "law_us_mean": 1e6 * float(np.mean(law)), "load": os.getloadavg()}))

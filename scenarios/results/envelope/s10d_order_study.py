"""The robust law's least worst noise gain against e T and order at 60 fps (issue 16, session 10).

Continuation in e T from the committed schedule's top row (47.07 1/s, order 3; padded with
zeros to the order asked), robust_law.design at each e T (starts: random restarts besides
the continuation start).  One JSON line per design.
Usage (repository root): python scenarios/results/envelope/s10d_order_study.py ORDER ET1,ET2,.. STARTS
"""
import json
import sys
import time

import yaml

from components.control.design_plant import PlantDesign, gain_schedule
from components.control.robust_law import design

order, eTs, starts = int(sys.argv[1]), [float(v) for v in sys.argv[2].split(",")], int(sys.argv[3])
doc = yaml.safe_load(open("scenarios/tuned/hold_and_ramp.yaml"))
top = [r for r in doc["controller"]["robust_schedules"]["60"] if abs(r["strain_rate"] - 47.0667) < 1e-3][0]
D = doc["design"]
T = D["frame_period"]
gain_at = gain_schedule(doc["plant_gain_schedule"], D["plant_gain"])
base = PlantDesign(strain_rate=47.0667, frame_period=T, latency=D["latency"], plant_gain=gain_at(47.0667),
                   tau_valve=D["tau_valve"], tau_hydraulic=0.0, sigma_meas=D["sigma_meas"])
init = top["coefficients"]
for eT in eTs:
    e = eT / T
    t0 = time.process_time()
    r = design(base.with_(strain_rate=e, plant_gain=gain_at(e)), 2.0, init=init, starts=starts, order=order)
    print(json.dumps(dict(eT=eT, e=round(e, 3), order=order, feasible=r["feasible"], noise_gain=round(r["noise_gain"], 3),
                          interval=r["gain_interval"], radius=round(r["radius"], 5), u_rms=r["u_rms"],
                          cpu=round(time.process_time() - t0, 1), coefficients=r["coefficients"])), flush=True)
    if r["feasible"]:
        init = r["coefficients"]

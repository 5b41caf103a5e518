"""Which true/model gain loses the robust rows on the linear loop at the e where the device's 1.3 case
is lost (issue 16, s11-e).  s11e_noise_isolation.py's loop (committed tuning, robust law, one frame of
latency, the commissioned valve lag), started at rest at the centre, white centroid noise 36 nm (the
contour's, measured), 4 s, noise seed 3; true gain k x the model's for each k of the list; the
frames' delay LATENCY_S (default T, what the rows were designed for; the device's frames are
T - t_exp / 2 = 15.667 ms old); 50 substeps a frame (0.33 ms: the delay is rounded to a substep).
Usage (repository root): python scenarios/results/envelope/s11e_gain_excess.py E_PER_S K1,K2,... [LATENCY_S]
"""
import json
import math
import sys

import numpy as np

from components.control.controller import TrackerController
from components.control.tracker import LossReason
from components.control.tuning import simulate_linear_loop

T, G, LAGS = 1 / 60, -1.87e-4, (1.07e-4,)
e = float(sys.argv[1])
d = float(sys.argv[3]) if len(sys.argv) > 3 else T
for k in [float(v) for v in sys.argv[2].split(",")]:
    ctl = TrackerController(name="ctl", law="robust", frame_rate=60.0, latency=T, plant_gain=G, tau_valve=LAGS[0],
                            tau_hydraulic=0.0, tuning="scenarios/tuned/hold_and_ramp.yaml", fill_time=0.0,
                            inject_time=0.0, hold_time=0.5, levels=[{"q": "2 uL/min", "hold": "100 s"}])
    r = simulate_linear_loop(ctl, e, 4.0, plant_gain=k * G, lags=LAGS, latency=d, substeps=50, x0=0.0, y0=1e-6, offset=0.0, sigma=36e-9, seed=3)
    lost = bool(r["lost"].any())
    i = int(np.argmax(r["lost"] > 0)) if lost else -1
    held = (r["t"] > 1.0) & (r["lost"] == 0)
    rms = math.sqrt(float(np.mean(r["x"][held] ** 2))) if held.any() else math.nan
    print(json.dumps({"e": e, "k": k, "latency_s": d, "lost": lost, "loss_time_s": float(r["t"][i]) if lost else None,
                      "loss_reason": LossReason(int(r["loss_reason"][i])).name if lost else None,
                      "x_rms_um": None if math.isnan(rms) else rms * 1e6}), flush=True)

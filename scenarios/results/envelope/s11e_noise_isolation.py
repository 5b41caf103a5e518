"""The 60 fps row on the linear delayed saddle with the camera's measured centre noise (issue 16, s11-e).

s10d_noise_isolation.py's loop (TrackerController with the committed tuning, robust law, in closed
loop with the exactly integrated linear plant: saddle at constant e, the commissioned valve lag, one
frame of latency), true gain k x the model's, white centroid noise sigma = each of the camera's
measured per-frame centre noises (scenarios/results/measurement/s11e_centre_noise.md, 5 um cell,
in focus, at rest: fluorescent contour / fit, brightfield contour / fit), three noise seeds.
Started at rest at the centre (offset 0, x0 0: only the noise drives it) or with the stagnation
point OFFSET off and the cell at X0.  One JSON row per run: lost (and why, when), x RMS after 1 s.
Usage (repository root): python scenarios/results/envelope/s11e_noise_isolation.py E_PER_S OFFSET_UM X0_UM [SIGMA_NM ...]
"""
import json
import math
import sys

import numpy as np

from components.control.controller import TrackerController
from components.control.tracker import LossReason
from components.control.tuning import simulate_linear_loop

T, G, LAGS = 1.0 / 60.0, -1.87e-4, (1.07e-4,)
e = float(sys.argv[1])
offset, x0 = (float(v) * 1e-6 for v in sys.argv[2:4])
sigmas = [float(v) * 1e-9 for v in sys.argv[4:]] or [0.0]
for k in (0.7, 1.0, 1.3):
    for sigma in sigmas:
        for seed in (3, 4, 5):
            ctl = TrackerController(name="ctl", law="robust", frame_rate=60.0, latency=T, plant_gain=G,
                                    tau_valve=LAGS[0], tau_hydraulic=0.0, tuning="scenarios/tuned/hold_and_ramp.yaml",
                                    fill_time=0.0, inject_time=0.0, hold_time=0.5,
                                    levels=[{"q": "2 uL/min", "hold": "100 s"}])
            r = simulate_linear_loop(ctl, e, 6.0, plant_gain=k * G, lags=LAGS, x0=x0, y0=1e-6, offset=offset,
                                     sigma=sigma, seed=seed)
            lost = bool(r["lost"].any())
            i = int(np.argmax(r["lost"] > 0)) if lost else -1
            held = (r["t"] > 1.0) & (r["lost"] == 0)
            rms = math.sqrt(float(np.mean(r["x"][held] ** 2))) if held.any() else math.nan
            print(json.dumps({"e": e, "offset_um": offset * 1e6, "x0_um": x0 * 1e6, "k": k, "sigma_nm": sigma * 1e9,
                              "seed": seed, "lost": lost,
                              "loss_time_s": float(r["t"][i]) if lost else None,
                              "loss_reason": LossReason(int(r["loss_reason"][i])).name if lost else None,
                              "x_rms_um": None if math.isnan(rms) else rms * 1e6,
                              "delta_max_abs": float(np.max(np.abs(r["delta"])))}), flush=True)

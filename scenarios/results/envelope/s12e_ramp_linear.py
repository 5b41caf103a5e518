"""s12-e isolating calculation: the climb to 50 1/s on the linear delayed saddle (issue 16).

The TrackerController (law scheduled, 60 fps) on tuning.simulate_linear_loop's exactly integrated
plant (frame age L = 15.667 ms, valve lag 0.107 ms, true gain k x the model's, 36 nm centroid
noise, 2 um stagnation offset).  e follows the device's climb: 37 1/s, then from t = 1 s
e(t) = E - (E - 37) exp(-(t - 1) / 0.5) (the e estimate of the 50 1/s runs rises so), and the
controller is given the same e.  Only the rows file changes between runs.
Usage (repository root): python scenarios/results/envelope/s12e_ramp_linear.py E TUNING.yaml ... -> one line
per file and gain factor (lost?, the loss time, x RMS over the last 2 s)."""
import math
import sys

import numpy as np

from components.control.controller import TrackerController
from components.control.tuning import simulate_linear_loop

T, D, LAGS, G = 1.0 / 60.0, 1.0 / 60.0 - 1e-3, (1.07e-4,), -7.2e-5
E = float(sys.argv[1])
ramp = lambda t: 37.0 if t < 1.0 else E - (E - 37.0) * math.exp(-(t - 1.0) / 0.5)
for f in sys.argv[2:]:
    for k in (1.0, 1.3, 0.7):
        for seed in (1, 2):
            ctl = TrackerController(name="ctl", law="scheduled", frame_rate=60.0, latency=T, plant_gain=G, tau_valve=LAGS[0],
                                    tau_hydraulic=0.0, tuning=f, fill_time=0.0, inject_time=0.0, hold_time=0.5,
                                    levels=[{"q": "2 uL/min", "hold": "100 s"}])
            r = simulate_linear_loop(ctl, ramp, 5.0, plant_gain=k * G, lags=LAGS, latency=D, substeps=50, x0=0.3e-6,
                                     y0=1e-6, offset=2e-6, sigma=0.036e-6, seed=seed)
            lost = bool(np.any(r["lost"]))
            tl = float(r["t"][np.argmax(r["lost"])]) if lost else math.nan
            late = r["t"] > 3.0
            print(f"{f.split('/')[-1]} E {E:g} k {k} seed {seed}: lost {lost} at {tl:.3f} s, x RMS (3-5 s) "
                  f"{np.std(r['x'][late]) * 1e6:.3f} um", flush=True)

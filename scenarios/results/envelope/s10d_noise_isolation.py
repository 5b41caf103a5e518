"""Is the centroid noise what loses 50 1/s at 60 fps? The linear delayed saddle (issue 16, session 10).

TrackerController with the committed tuning (robust law, its order-5 rows at 48-50.7 1/s) in
closed loop with the exactly integrated linear plant (tuning.simulate_linear_loop: saddle at
constant e, the commissioned valve lag, one frame of latency, the stagnation point 2 um off),
true gain k x the model's, white centroid noise sigma.  Prints per (k, sigma): lost (and why,
when) and the position RMS after 1 s.
Usage (repository root): python scenarios/results/envelope/s10d_noise_isolation.py E_PER_S [OFFSET_UM X0_UM]
(defaults 2 and 0.5: the loop started at e with the stagnation point OFFSET off and the cell at X0;
0 0: started at rest at the centre, so only the noise drives it).
"""
import math
import sys

import numpy as np

from components.control.controller import TrackerController
from components.control.tracker import LossReason
from components.control.tuning import simulate_linear_loop

T, G, LAGS = 1.0 / 60.0, -1.87e-4, (1.07e-4,)
e = float(sys.argv[1])
offset, x0 = (float(v) * 1e-6 for v in (sys.argv[2:4] if len(sys.argv) > 3 else (2.0, 0.5)))
for k in (0.7, 1.0, 1.3):
    for sigma in (0.0, 0.03e-6, 0.1e-6, 0.3e-6):
        ctl = TrackerController(name="ctl", law="robust", frame_rate=60.0, latency=T, plant_gain=G, tau_valve=LAGS[0],
                                tau_hydraulic=0.0, tuning="scenarios/tuned/hold_and_ramp.yaml", fill_time=0.0,
                                inject_time=0.0, hold_time=0.5, levels=[{"q": "2 uL/min", "hold": "100 s"}])
        r = simulate_linear_loop(ctl, e, 6.0, plant_gain=k * G, lags=LAGS, x0=x0, y0=1e-6, offset=offset,
                                 sigma=sigma, seed=3)
        lost = bool(r["lost"].any())
        i = int(np.argmax(r["lost"] > 0)) if lost else -1
        held = (r["t"] > 1.0) & (r["lost"] == 0)
        rms = math.sqrt(float(np.mean(r["x"][held] ** 2))) if held.any() else math.nan
        print(f"e {e:g} 1/s  offset {offset * 1e6:g} um  x0 {x0 * 1e6:g} um  k {k:.1f}  sigma {sigma * 1e6:.2f} um: "
              + (f"lost at {r['t'][i]:.2f} s ({LossReason(int(r['loss_reason'][i])).name})" if lost else "held")
              + f", x RMS after 1 s {rms * 1e6:.3f} um", flush=True)

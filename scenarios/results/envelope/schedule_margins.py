"""The LQG loop the controller runs between schedule rows: radius and critical mode (issue 16).

For a tuning file (default scenarios/tuned/hold_and_ramp.yaml) and strain rates E: the
schedule interpolated as the controller does (tuning.schedule_row_at), the loop's spectral
radius for the true/model gain factors 0.7, 1.0, 1.3, its lower/upper gain margin, and the
frequency of the dominant closed-loop mode near the lower margin.  Usage (repository root):
python scenarios/results/envelope/schedule_margins.py [TUNING] [E ...]
"""
import math
import sys

import numpy as np
import yaml

from components.control.design_plant import PlantDesign, closed_loop, gain_schedule, lqg_gain
from components.control.tuning import _gain_margin, _um, schedule_row_at

path = sys.argv[1] if len(sys.argv) > 1 else "scenarios/tuned/hold_and_ramp.yaml"
es = [float(v) for v in sys.argv[2:]] or [25.1, 29.6, 33.0]
tun = yaml.safe_load(open(path))
rows = tun["controller"]["lqg_schedule"]
G_at = gain_schedule(tun["plant_gain_schedule"], tun["design"]["plant_gain"])
dz = tun["design"]
base = PlantDesign(frame_period=dz["frame_period"], latency=dz["latency"], tau_valve=dz["tau_valve"],
                   tau_hydraulic=0.0, sigma_meas=dz["sigma_meas"])
T = base.frame_period


def loop(e, f):
    u_ref, qb, qp = schedule_row_at(rows, e)
    d = _um(base.with_(strain_rate=e, plant_gain=G_at(e)))
    K = lqg_gain(d, x_weight=1.0, u_weight=1.0 / u_ref ** 2)
    return closed_loop(d, "lqg", None, f, lqr_K=K, kalman_design=d.with_(q_bias=qb * 1e12, q_position=qp * 1e12))[0]


for e in es:
    margin = _gain_margin(lambda f: max(abs(np.linalg.eigvals(loop(e, f)))) < 1.0)
    z = np.linalg.eigvals(loop(e, margin[0]))
    i = np.argmax(abs(z))
    radii = [max(abs(np.linalg.eigvals(loop(e, f)))) for f in (0.7, 1.0, 1.3)]
    print(f"e {e:6.2f} 1/s: radius at 0.7/1.0/1.3 " + " ".join(f"{r:.4f}" for r in radii)
          + f"; gain margin {margin}; mode at the lower margin {abs(np.angle(z[i])) / (2 * math.pi * T):.2f} Hz")

"""What a wider upper gain margin costs the robust law in noise gain (issue 16, s11-e).

The device's 1.3 case is lost at 45-47.6 1/s on the climb (s11e runs), where the committed rows'
upper gain bound is 1.35-1.42 (tuning file's gain_interval): the device runs the 1.3 case above the
rows' range.  This designs single rows (robust_law.design, order 5, continuation from the committed
row nearest below) for k ranges [0.7, 1.3] / [0.7, 1.4] / [0.7, 1.5] at e = 45, 47, 50 1/s on the
committed design plant (G from the tuning file's plant_gain_schedule), with the command-limit
constraint at the committed design noise sigma_meas = 0.3 um and at the camera's measured 36 nm
(contour, scenarios/results/measurement/s11e_centre_noise.md), and prints the least worst-case
noise gain found, the exact gain interval and feasibility.
Usage (repository root): python scenarios/results/envelope/s11e_wider_margin.py
"""
import json
from pathlib import Path

import yaml

from components.control.design_plant import PlantDesign, gain_schedule
from components.control.robust_law import design

tun = yaml.safe_load(Path("scenarios/tuned/hold_and_ramp.yaml").read_text())
d0 = PlantDesign(**{k: v for k, v in tun["design"].items()}, strain_rate=30.0)
G = gain_schedule(tun["plant_gain_schedule"], d0.plant_gain)   # delta_max 0.15 V: components/device.py
rows = tun["controller"]["robust_schedules"]["60"]

for sigma in (0.3e-6, 36e-9):
    for k_hi in (1.3, 1.4, 1.5):
        for e in (45.0, 47.0, 50.0):
            init = max((r for r in rows if r["strain_rate"] <= e), key=lambda r: r["strain_rate"])["coefficients"]
            order = 5
            r = design(d0.with_(strain_rate=e, plant_gain=G(e), sigma_meas=sigma), 0.15, (0.7, k_hi), init=init,
                       order=order, starts=2)
            print(json.dumps({"sigma_meas_nm": sigma * 1e9, "k_range": [0.7, k_hi], "e": e, "eT": e / 60, "order": order,
                              "feasible": r["feasible"],
                              "noise_gain": r["noise_gain"], "gain_interval": r["gain_interval"],
                              "u_rms_V": r["u_rms"], "coefficients": r["coefficients"]}), flush=True)

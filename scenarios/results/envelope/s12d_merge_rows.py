"""The committed 60 fps robust schedule of s12-d: the rows designed for [0.7, 1.3] (s12d_tuned_n24.yaml)
below CUT 1/s and those designed for [0.7, 1.4] (s12d_tuned_k14.yaml) from CUT up, both at the frame's
age 15.67 ms, order 5, command noise 0.1 um.  Why two: in the device the [0.7, 1.3] rows lose the 1.3
case at 45-48 1/s (the device's 1.3 case behaves like k ~1.38-1.40 on the design model), the [0.7, 1.4]
rows hold it to 49; below 40 1/s the [0.7, 1.4] rows lose the saturation-recovery test at 20 1/s
(tests/test_robust_law.py) that the [0.7, 1.3] rows pass.  The junction's interpolated design holds
[0.675, 1.498] (printed).  Writes the 60 fps robust_schedules / robust_design / robust_max_strain_rate
(robust_law.robust_top on [0.7, 1.3]) of scenarios/tuned/hold_and_ramp.yaml, the rest kept.
Usage (repository root): python scenarios/results/envelope/s12d_merge_rows.py [CUT]
"""
import sys
from pathlib import Path

import numpy as np
import yaml

from components.control import robust_law as rl
from components.control.design_plant import PlantDesign, gain_schedule

cut = float(sys.argv[1]) if len(sys.argv) > 1 else 40.0
E = Path("scenarios/results/envelope")
lo = yaml.safe_load((E / "s12d_tuned_n24.yaml").read_text())
hi = yaml.safe_load((E / "s12d_tuned_k14.yaml").read_text())
rows = [r for r in lo["controller"]["robust_schedules"]["60"] if r["strain_rate"] < cut] + \
       [r for r in hi["controller"]["robust_schedules"]["60"] if r["strain_rate"] >= cut]
des = lo["controller"]["robust_design"]["60"]
d = PlantDesign(**lo["design"], strain_rate=cut).with_(latency=des["latency"])
ga = gain_schedule(lo["plant_gain_schedule"], d.plant_gain)
es = np.geomspace(0.9 * cut, 1.1 * cut, 21)
iv = np.array([rl.gain_interval(rl.plant_polynomials(d.with_(strain_rate=e, plant_gain=ga(e))), rl.coefficients_at(rows, e))
               for e in es])
print(f"junction {cut:g} 1/s: interpolated interval [{iv[:, 0].max():.3f}, {iv[:, 1].min():.3f}] over 0.9-1.1 x")
top = rl.robust_top(d, rows, (0.7, 1.3), ga)
p = Path("scenarios/tuned/hold_and_ramp.yaml")
doc = yaml.safe_load(p.read_text())
doc["controller"]["robust_schedules"]["60"] = rows
doc["controller"].setdefault("robust_design", {})["60"] = dict(
    des, gain_factors=[0.7, 1.3], gain_factors_from=dict(strain_rate=cut, gain_factors=[0.7, 1.4]))
doc["limits"]["robust_max_strain_rate"]["60"] = round(top, 3)
p.write_text(yaml.safe_dump(doc, sort_keys=False))
print(f"{len(rows)} rows, robust limit on [0.7, 1.3] {top:.2f} 1/s; wrote {p}")

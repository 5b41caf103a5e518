"""Extend the committed 60 fps robust schedule above its robust limit at a higher order (issue 16).

The rows up to the schedule's robust limit (47.07 1/s, order 3) are kept (padded with zeros
they are the same controllers at order ORDER); above it designs of order ORDER are found by
continuation in e T from the top row (robust_law.design: least worst noise gain, stable for
every gain factor of a grid on [0.7, 1.3], radius < 0.99, 3 u_rms < delta_max), then rows are
inserted where the interpolated design misses [0.7, 1.3] at an interval's log-midpoint.
Usage (repository root): python scenarios/results/envelope/s10d_extend.py ORDER ET1,ET2,.. [--write]
(--write: the rows replace those above the limit in scenarios/tuned/hold_and_ramp.yaml and
the limit becomes the highest row that, with the midpoints below it, holds [0.7, 1.3]).
"""
import json
import math
import sys
from pathlib import Path

import yaml

from components.control.design_plant import PlantDesign, gain_schedule
from components.control.robust_law import design, interval_at

TUNED = Path("scenarios/tuned/hold_and_ramp.yaml")
order, eTs, write = int(sys.argv[1]), [float(v) for v in sys.argv[2].split(",")], "--write" in sys.argv
doc = yaml.safe_load(TUNED.read_text())
D = doc["design"]
T, limit = D["frame_period"], float(doc["limits"]["robust_max_strain_rate"]["60"])
gain_at = gain_schedule(doc["plant_gain_schedule"], D["plant_gain"])
base = PlantDesign(strain_rate=limit, frame_period=T, latency=D["latency"], plant_gain=gain_at(limit),
                   tau_valve=D["tau_valve"], tau_hydraulic=D["tau_hydraulic"], sigma_meas=D["sigma_meas"])
at = lambda e: base.with_(strain_rate=float(e), plant_gain=gain_at(e))
rows = [r for r in doc["controller"]["robust_schedules"]["60"] if r["strain_rate"] <= limit + 1e-6]


def row(e, init):
    r = dict(strain_rate=round(float(e), 4), **design(at(e), 2.0, init=init, order=order, starts=4))
    print(json.dumps({k: r[k] for k in ("strain_rate", "feasible", "noise_gain", "gain_interval", "u_rms")}), flush=True)
    return r


new = []
for eT in eTs:
    r = row(eT / T, (new or rows)[-1]["coefficients"])
    if not r["feasible"]:
        break
    new.append(r)
ok = lambda r: r["feasible"] and r["gain_interval"][0] <= 0.7 and r["gain_interval"][1] >= 1.3
for _ in range(3):                     # midpoints of the interpolated schedule
    table, added = rows[-1:] + new, []
    for lo, hi in zip(table[:-1], table[1:]):
        e_mid = math.sqrt(lo["strain_rate"] * hi["strain_rate"])
        k1, k2 = interval_at(at(e_mid), rows + new)
        print(f"midpoint {e_mid:.3f}: [{k1:.4f}, {k2:.4f}]", flush=True)
        if not (k1 <= 0.7 and k2 >= 1.3):
            r = row(e_mid, lo["coefficients"])
            if r["feasible"]:
                added.append(r)
    if not added:
        break
    new = sorted(new + added, key=lambda r: r["strain_rate"])
top = limit
for lo, hi in zip(rows[-1:] + new, new):
    k1, k2 = interval_at(at(math.sqrt(lo["strain_rate"] * hi["strain_rate"])), rows + new)
    if not (ok(hi) and k1 <= 0.7 and k2 >= 1.3):
        break
    top = hi["strain_rate"]
print(f"robust limit at order {order}: {top:.3f} 1/s (e T {top * T:.4f})")
if write:
    doc["controller"]["robust_schedules"]["60"] = rows + new
    doc["limits"]["robust_max_strain_rate"]["60"] = round(top, 3)
    TUNED.write_text(yaml.safe_dump(doc, sort_keys=False))
    print(f"wrote {TUNED}")

"""s12-e: the 60 fps robust rows from CUT 1/s up re-designed robust to the valves' DAC latch (issue 16).

The controller's command for frame k acts when the valve drive next latches its input: at 60 fps
and the drive's 1 kHz DAC (components/data/drive_tue_dacs.yaml) that is 0, 1/3 or 2/3 ms after
the frame instant, cycling (s12e_latch_loop.latch_delays).  The committed rows were designed for
the frame's age alone (L = T - t_exp / 2 = 15.667 ms); on the exact periodic loop with the latch
their 1.3 edge at 49-50 1/s falls from 1.41-1.43 to 1.07-1.09 (s12e_latch_loop.py), a cliff
between L and L + 0.17 ms.  Here each row from CUT up is designed (robust_law.design, order 5,
[0.7, 1.3], command noise 0.1 um) to be robustly stable at the three actuation delays
L + (0, 1/3, 2/3) ms at once, by continuation in e started from the committed row at CUT; rows
below CUT are kept (they pass the saturation-recovery test).  Every row and log-midpoint is
checked at the three delays; the schedule ends at the last e where both hold.

Usage (repository root): python scenarios/results/envelope/s12e_latch_rows.py CUT E_TOP STEP OUT.yaml [RATIOS]
(writes a copy of scenarios/tuned/hold_and_ramp.yaml with the 60 fps robust rows replaced).  With
RATIOS (e.g. 1.03) the rows are instead designed at the frame's age alone and robust for plants
whose e is r x the row's (robust_law.design strain_rate_ratios), checked at e and r e."""
import math
import sys
import time
from pathlib import Path

import yaml

from components.control import robust_law as rl
from components.control.design_plant import PlantDesign, gain_schedule

cut, e_top, step, out = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), Path(sys.argv[4])
ratios = [float(v) for v in sys.argv[5].split(",")] if len(sys.argv) > 5 else []
doc = yaml.safe_load(Path("scenarios/tuned/hold_and_ramp.yaml").read_text())
old = doc["controller"]["robust_schedules"]["60"]
des = doc["controller"]["robust_design"]["60"]
T = 1.0 / 60.0
L = des["latency"]
extra = [] if ratios else [L + 1.0 / 3000.0, L + 2.0 / 3000.0]
ga = gain_schedule(doc["plant_gain_schedule"], doc["design"]["plant_gain"])
base = PlantDesign(**doc["design"]).with_(latency=L)
at = lambda e: base.with_(strain_rate=float(e), plant_gain=ga(float(e)))
k_range = (0.7, 1.3)


def interval_all(e, rows):
    """The interpolated schedule's gain interval at e, the worst over the three delays."""
    c = rl.coefficients_at(rows, e)
    ivs = [rl.gain_interval(rl.plant_polynomials(at(e).with_(latency=lat)), c) for lat in [L] + extra]
    ivs += [rl.gain_interval(rl.plant_polynomials(at(e).with_(strain_rate=r * e)), c) for r in ratios]
    if any(math.isnan(v[0]) for v in ivs):
        return [math.nan, math.nan]
    return [round(max(v[0] for v in ivs), 4), round(min(v[1] for v in ivs), 4)]


kept = [r for r in old if r["strain_rate"] < cut]
init = rl.coefficients_at(old, cut)
new, e = [], cut
t0 = time.process_time()
while e <= e_top + 1e-9:
    r = rl.design(at(e), des["delta_max"], k_range, init=init, order=des["order"],
                  sigma_command=des["sigma_command"], latencies=extra, strain_rate_ratios=ratios)
    print(f"e {e:7.3f}: feasible {r['feasible']}, interval {r['gain_interval']}, noise gain {r['noise_gain']:.1f}, "
          f"u_rms {r['u_rms']:.3f} V, radius {r['radius']:.4f} ({time.process_time() - t0:.0f} s CPU)", flush=True)
    if not r["feasible"]:
        break
    new.append(dict(strain_rate=round(e, 4), **r))
    init = r["coefficients"]
    e += step
rows = kept + new
# every row and log-midpoint from below CUT up, at the three delays
top = 0.0
checks = []
for lo, hi in zip(rows[:-1], rows[1:]):
    if hi["strain_rate"] < 0.8 * cut:
        continue
    em = math.sqrt(lo["strain_rate"] * hi["strain_rate"])
    iv_m, iv_r = interval_all(em, rows), interval_all(hi["strain_rate"], rows)
    checks.append(dict(e_mid=round(em, 3), mid=iv_m, e_row=hi["strain_rate"], row=iv_r))
    print(f"  check mid {em:7.3f} {iv_m}, row {hi['strain_rate']:7.3f} {iv_r}")
    if not (iv_m[0] <= 0.7 and iv_m[1] >= 1.3 and iv_r[0] <= 0.7 and iv_r[1] >= 1.3):
        break
    top = hi["strain_rate"]
print(f"{len(new)} new rows from {cut:g}; robust on [0.7, 1.3] at the three delays to {top:g} 1/s")
doc["controller"]["robust_schedules"]["60"] = rows
doc["controller"]["robust_design"]["60"] = dict(
    des, gain_factors=[0.7, 1.3], gain_factors_from=dict(strain_rate=cut, gain_factors=[0.7, 1.3],
                                                        latencies=[round(v, 9) for v in [L] + extra],
                                                        strain_rate_ratios=[1.0] + ratios))
doc["limits"]["robust_max_strain_rate"]["60"] = round(top, 3)
out.write_text(yaml.safe_dump(doc, sort_keys=False))
print(f"wrote {out}")

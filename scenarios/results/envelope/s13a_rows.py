"""s13-a: the 60 fps robust rows from CUT 1/s up designed for the loop the device runs (issue 16).

With the camera imaging the cell at its exposure midpoint (components/camera/camera.py, s13-a), the
60 fps loop is the delayed saddle the rows are designed on (frame age L = T - t_exp / 2) plus the
valve drive's 1 kHz DAC latch: frame k's command acts 0, 1/3 or 2/3 ms after t_k, cycling over three
frames.  On the exact periodic loop (tests/robust_loop.periodic_radius) that latch is, to 0.003 in
the gain edges, the LTI loop at the mean actuation delay L + 1/3 ms (scenarios/results/envelope.md,
s12-e).  So each row from CUT up is designed (robust_law.design, order 5, command noise 0.1 um) at
L + 1/3 ms for the gain range [0.7, K_HI], by continuation in e from the committed row at CUT; rows
below CUT are kept.  Then every row and log-midpoint from 0.8 CUT up is checked on the exact
periodic loop: its upper and lower gain edges (bisection of the monodromy radius = 1 in k); the
schedule's limit is the last e where both edges contain [0.7, 1.3] with the margin asked
(``--margin``, default 0.03 on the upper edge: the pumps' pulses and the estimate move the cell's
e by 1-3 %).

Usage (repository root):
    python scenarios/results/envelope/s13a_rows.py CUT E_TOP STEP K_HI OUT.yaml [--margin M]
writes a copy of scenarios/tuned/hold_and_ramp.yaml with the 60 fps robust rows replaced."""
import argparse
import math
import sys
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "tests"))
from robust_loop import latch_delays, periodic_radius  # noqa: E402

from components.control import robust_law as rl  # noqa: E402
from components.control.design_plant import PlantDesign, gain_schedule  # noqa: E402

DAC_RATE = 1000.0          # components/data/drive_tue_dacs.yaml

ap = argparse.ArgumentParser()
ap.add_argument("cut", type=float)
ap.add_argument("e_top", type=float)
ap.add_argument("step", type=float)
ap.add_argument("k_hi", type=float)
ap.add_argument("out")
ap.add_argument("--margin", type=float, default=0.03)
a = ap.parse_args()
doc = yaml.safe_load(Path("scenarios/tuned/hold_and_ramp.yaml").read_text())
old = doc["controller"]["robust_schedules"]["60"]
des = doc["controller"]["robust_design"]["60"]
T = 1.0 / 60.0
L = des["latency"]
taus = latch_delays(T, DAC_RATE)
L_design = L + sum(taus) / len(taus)
ga = gain_schedule(doc["plant_gain_schedule"], doc["design"]["plant_gain"])
base = PlantDesign(**doc["design"]).with_(latency=L_design)
at = lambda e: base.with_(strain_rate=float(e), plant_gain=ga(float(e)))
lags = base.lags


def periodic_edges(rows, e):
    """(k_lo, k_hi) of the exact periodic loop with the latch at e (bisection on the radius = 1)."""
    stable = lambda k: periodic_radius(rows, T, e, k, lags, L, taus) < 1.0
    if not stable(1.0):
        return math.nan, math.nan

    def edge(k_in, k_out):
        if stable(k_out):
            return k_out
        for _ in range(30):
            k = 0.5 * (k_in + k_out)
            k_in, k_out = (k, k_out) if stable(k) else (k_in, k)
        return k_in
    return round(edge(1.0, 0.3), 4), round(edge(1.0, 2.5), 4)


kept = [r for r in old if r["strain_rate"] < a.cut]
init = rl.coefficients_at(old, a.cut)
new, e = [], a.cut
t0 = time.process_time()
while e <= a.e_top + 1e-9:
    r = rl.design(at(e), des["delta_max"], (0.7, a.k_hi), init=init, order=des["order"],
                  sigma_command=des["sigma_command"])
    print(f"e {e:7.3f}: feasible {r['feasible']}, interval {r['gain_interval']}, noise gain {r['noise_gain']:.1f}, "
          f"u_rms {r['u_rms']:.3f} V ({time.process_time() - t0:.0f} s CPU)", flush=True)
    if not r["feasible"]:
        break
    new.append(dict(strain_rate=round(e, 4), **r))
    init = r["coefficients"]
    e += a.step
rows = kept + new
top, checks = 0.0, []
for lo, hi in zip(rows[:-1], rows[1:]):
    if hi["strain_rate"] < 0.8 * a.cut:
        continue
    em = math.sqrt(lo["strain_rate"] * hi["strain_rate"])
    iv_m, iv_r = periodic_edges(rows, em), periodic_edges(rows, hi["strain_rate"])
    checks.append(dict(e_mid=round(em, 3), mid=iv_m, e_row=hi["strain_rate"], row=iv_r))
    print(f"  periodic edges: mid {em:7.3f} {iv_m}, row {hi['strain_rate']:7.3f} {iv_r}", flush=True)
    ok = lambda iv: iv[0] <= 0.7 and iv[1] >= 1.3 + a.margin
    if not (ok(iv_m) and ok(iv_r)):
        break
    top = hi["strain_rate"]
print(f"{len(new)} new rows from {a.cut:g}; periodic loop holds [0.7, {1.3 + a.margin:g}] to {top:g} 1/s")
doc["controller"]["robust_schedules"]["60"] = rows
doc["controller"]["robust_design"]["60"] = dict(
    des, gain_factors_from=dict(strain_rate=a.cut, gain_factors=[0.7, a.k_hi], latency=round(L_design, 9),
                                dac_rate=DAC_RATE, periodic_check_margin=a.margin))
doc["limits"]["robust_max_strain_rate"]["60"] = round(top, 3)
Path(a.out).write_text(yaml.safe_dump(doc, sort_keys=False))
print(f"wrote {a.out}")

"""The robust law's 60 fps rows re-designed for the delay the device's frames really have (s11-e).

The camera delivers frame k at t_k + T and reports its exposure midpoint t_k + t_exp / 2, so the
position a frame shows is T - t_exp / 2 old when the law acts (15.67 ms with the 2 ms exposure), while
the committed rows were designed for d = T (the tuning file's design latency).  This re-runs the
committed design (tuning.robust_schedule, gain factors 0.7-1.3, the tuning file's design plant and
G schedule, delta_max 0.15 V) at d = T - t_exp / 2, order 5, and writes a copy of the tuning file
with these rows as its 60 fps robust schedule to OUT_YAML (the committed file is not touched; the
copy's design block keeps d = T: it is what the LQG schedule was tuned with).
Usage (repository root): python scenarios/results/envelope/s11e_retune_delay.py OUT_YAML [T_EXP_S] [N_ROWS]
"""
import sys
from pathlib import Path

import yaml

from components.control.design_plant import PlantDesign, gain_schedule
from components.control.tuning import robust_schedule

out = Path(sys.argv[1])
t_exp = float(sys.argv[2]) if len(sys.argv) > 2 else 2e-3
n = int(sys.argv[3]) if len(sys.argv) > 3 else 12
src = Path("scenarios/tuned/hold_and_ramp.yaml")
tun = yaml.safe_load(src.read_text())
d = PlantDesign(**tun["design"], strain_rate=30.0)
d = d.with_(latency=d.frame_period - t_exp / 2)
print(f"design latency {d.latency * 1e3:.3f} ms (T {d.frame_period * 1e3:.3f} ms, t_exp {t_exp * 1e3:g} ms)", flush=True)
res = robust_schedule(d, 0.15, (0.7, 1.0, 1.3), gain_schedule(tun["plant_gain_schedule"], d.plant_gain),
                      eT_range=(0.1, 0.845), n=n, order=5, log=lambda s: print(s, flush=True))
print(f"robust limit {res['max_strain_rate']:.2f} 1/s", flush=True)
tun["controller"]["robust_schedules"]["60"] = res["rows"]
out.write_text(yaml.safe_dump(tun, sort_keys=False))

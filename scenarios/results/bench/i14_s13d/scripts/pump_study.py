"""The main job's cell answers and cost with the pump's micro-step model changed, one change at a
time, over camera seeds: per run the summary keys, per level the RMS of the true cell x while held
at that level (the report's held mask split by controller.level), the level's mean D and its
standard error, the strain-rate ripple (std of chip.strain_rate over the level's last half), and
the cost (simulation CPU and wall, master and solver steps).  Each run in its own process
(``cosim run``), variants alternated within a seed.
python pump_study.py OUT SEEDS VARIANT [VARIANT ...]; VARIANT is NAME or NAME:key=value,key=value
(keys under components.pump_main/pump_cell.parameters, set on both pumps), e.g.
pulse  mean:fidelity=mean  fast:step_natural_frequency=1500Hz"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

from cosim.results import load_results

out_path, seeds = sys.argv[1], [int(s) for s in sys.argv[2].split(",")]
variants = []
for v in sys.argv[3:]:
    name, _, sets = v.partition(":")
    variants.append((name, [s for s in sets.split(",") if s]))


def per_level(path):
    from components.control.supervisor import Phase
    res = load_results(path)
    a, t = {k: res.frame[k].to_numpy() for k in res.frame.columns}, res.frame.index.to_numpy()
    phase, lost, level, x = a["controller.phase"], a["controller.lost"], a["controller.level"], a["transport.x"]
    held = (phase >= Phase.HOLD) & (phase <= Phase.DONE) & (lost < 0.5)
    ramp = (phase == Phase.RAMP) & (lost < 0.5)
    rows = []
    for lv in np.unique(level[held]):
        m = held & (level == lv)
        tt, xx = t[m], x[m]
        w = np.diff(tt)
        rms = math.sqrt(float(np.sum(0.5 * (xx[1:] ** 2 + xx[:-1] ** 2) * w) / np.sum(w))) * 1e6 if len(tt) > 1 else None
        r = ramp & (level == lv)
        idx = np.flatnonzero(r)
        idx = idx[t[idx] >= 0.5 * (t[idx[0]] + t[idx[-1]])] if len(idx) else idx
        e = a["chip.strain_rate"][idx]
        rows.append({"level": int(lv), "x_rms_um": rms, "e_mean": float(np.mean(e)) if len(e) else None,
                     "e_std": float(np.std(e)) if len(e) else None})
    return rows


with open(out_path, "a") as fo:
    for seed in seeds:
        for name, sets in variants:
            over = ["--set", f"components.camera.parameters.seed={seed}"]
            for s in sets:
                for pump in ("pump_main", "pump_cell"):
                    over += ["--set", f"components.{pump}.parameters.{s}"]
            with tempfile.TemporaryDirectory() as d:
                cmd = ["cosim", "run", "scenarios/hold_and_ramp.yaml", "--out", f"{d}/r", "--no-plots", "--quiet"] + over
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
                s = json.load(open(f"{d}/r/summary.json"))
                levels = per_level(f"{d}/r/results.h5")
            for row, D in zip(levels, s.get("D_at_hold_levels", [])):
                row.update(D_minus_true_se=(D["D"] - D["D_true"]) / D["D_sigma_mean"] if D.get("D_sigma_mean") else None)
            rec = {"seed": seed, "variant": name, "sets": sets, "load": os.getloadavg()[0],
                   "summary": {k: v for k, v in s.items() if k != "D_at_hold_levels"},
                   "D_at_hold_levels": s.get("D_at_hold_levels"), "levels": levels}
            fo.write(json.dumps(rec) + "\n")
            fo.flush()
            print(seed, name, s["status"], s.get("capture_time_s"), s.get("levels_completed"),
                  s.get("highest_strain_rate_held_per_s"), s.get("position_error_rms_um"), s.get("wall_time_s"),
                  [round(r["x_rms_um"] or 0, 3) for r in levels], flush=True)

"""How often the controller's once-per-grid-point work runs over a replay of the main job's
controller inputs (record.py of i14_s9c, open loop): distinct e grid points visited by the
tracker (1e-3 in ln e), switches between them, gap-grid changes (GAP_QUANTUM) and the caches they
clear, the LQG's DARE solves and their distinct keys, the e model's re-centres, node builds.

    python grid_points.py RECORDING.pkl ROOT   # ROOT: the tree whose components is imported -> one JSON line
"""
import json
import math
import os
import pickle
import sys
from collections import Counter

sys.path.insert(0, sys.argv[2])
rec = pickle.load(open(sys.argv[1], "rb"))["controller"]
import components.control.controller as ctlmod  # noqa: E402
import components.control.tracker as trk  # noqa: E402

counts = Counter()
dare_keys = []


def count(obj, attr, key, record=None):
    f = getattr(obj, attr)

    def w(*a, **k):
        counts[key] += 1
        if record is not None:
            record(*a, **k)
        return f(*a, **k)
    setattr(obj, attr, w)


def on_dare(design, x_weight, u_weight):
    dare_keys.append((round(design.strain_rate, 9), design.plant_gain, u_weight))


count(ctlmod, "lqr_gain_undelayed", "dare", on_dare)
count(trk.DiscreteModel, "_transition_now", "node_transitions")
count(trk.DiscreteModel, "_noise_now", "node_noise")
count(trk.InterpolatedModel, "_transition_now", "interp_transitions")
count(trk.InterpolatedModel, "_noise_now", "interp_noise")
count(trk.SaddleTracker, "forget_models", "forget_models")
comp = ctlmod.TrackerController(*rec["init"][0], **rec["init"][1])
grid, gaps, lqg_keys = [], [], []
for t_k, u, du, t in rec["frames"]:
    comp.t = t
    comp.du[:] = du
    comp.sample(t_k, u.copy())
    tr = comp.tracker
    if tr.e is not None:
        grid.append(round(math.log(tr.e) / trk.SaddleTracker.E_QUANTUM))
        lqg_keys.append(round(math.log(max(comp.e_used, comp.p.strain_rate_min)) / 0.02))
    gaps.append(comp._gap)
switch = sum(1 for a, b in zip(grid, grid[1:]) if a != b)
revisits = switch + 1 - len(set(grid))
gap_switch = sum(1 for a, b in zip(gaps, gaps[1:]) if a != b)
print(json.dumps({
    "frames": len(rec["frames"]), "grid_points_visited": len(set(grid)), "grid_switches": switch,
    "grid_revisits": revisits, "gap_grid_values": len(set(gaps)), "gap_grid_switches": gap_switch,
    "lqg_keys_visited": len(set(lqg_keys)),
    "lqg_key_switches": sum(1 for a, b in zip(lqg_keys, lqg_keys[1:]) if a != b),
    "dare_solves": counts["dare"], "dare_distinct": len(set(dare_keys)),
    "dare_distinct_e": len({k[0] for k in dare_keys}),
    "recentres": comp.e_model.recentred, **{k: v for k, v in counts.items() if k != "dare"},
    "load": os.getloadavg()}))

"""CPU per new grid point of the tracker's models (the x and y models and the discretisations
a frame uses: the frame interval, the two input segments and the law's prediction interval for
x, the frame interval for y), variants interleaved in ONE process: the controller built from
the recording's constructor arguments, e swept over 18 .. 34 1/s (the main job's levels) on
fresh grid points, blocks of BLOCK points alternating between the variants, REPEATS sweeps.

    python new_grid_point_cost.py RECORDING.pkl REPEATS BLOCK NAME=ROOT NAME=ROOT

Also the median over blocks of the ratio of the two variants' CPU on the same block (the
blocks adjacent in time, so a load burst mostly hits both).
"""
import json
import math
import os
import pickle
import sys
import time

rec = pickle.load(open(sys.argv[1], "rb"))["controller"]
repeats, block = int(sys.argv[2]), int(sys.argv[3])
variants = [a.split("=", 1) for a in sys.argv[4:]]
roots = [r for _, r in variants]


def load(root):
    for name in [m for m in sys.modules if m == "components" or m.startswith("components.")]:
        del sys.modules[name]
    sys.path[:] = [root] + [p for p in sys.path if p not in roots]
    from components.control.controller import TrackerController
    return TrackerController


classes = {name: load(root) for name, root in variants}


def disc(model):
    """The object that discretises ``model``: itself (this branch), or a LinearKalman using it
    (before, where the filter held the discretisation methods)."""
    if hasattr(model, "_transition"):
        return model
    LinearKalman = type(model).__init__.__globals__["LinearKalman"]      # the variant's own
    k = LinearKalman.__new__(LinearKalman)
    k.use_model(model)
    return k
T = 1.0 / 60
dts = (T, 1e-3, T - 1e-3)
ks = list(range(round(math.log(18.0) / 1e-3), round(math.log(34.0) / 1e-3)))
spent = {name: [] for name in classes}
pairs = []                 # per block: CPU of each variant on the same points, adjacent in time
for rep in range(repeats):
    comps = {name: cls(*rec["init"][0], **rec["init"][1]) for name, cls in classes.items()}
    for comp in comps.values():
        comp._gap = 30e-6
    cpu = {name: 0.0 for name in classes}
    for b0 in range(0, len(ks), block):
        here = {}
        for name in (list(comps) if (b0 // block + rep) % 2 == 0 else list(reversed(comps))):
            tr = comps[name].tracker
            c0 = time.process_time()
            for k in ks[b0:b0 + block]:
                mx, my = (disc(m) for m in tr._models_at(math.exp(1e-3 * k)))
                for dt in dts:
                    mx._transition(dt)
                mx._noise(T)
                my._transition(T)
                my._noise(T)
            here[name] = time.process_time() - c0
            cpu[name] += here[name]
        pairs.append(here)
    for name in classes:
        spent[name].append(1e6 * cpu[name] / len(ks))
first, second = list(classes)[:2]
ratios = sorted(p[first] / p[second] for p in pairs)
print(json.dumps({"points": len(ks), "us_per_new_grid_point": spent,
                  f"median_block_ratio_{first}_over_{second}": ratios[len(ratios) // 2],
                  "block_ratio_quartiles": [ratios[len(ratios) // 4], ratios[3 * len(ratios) // 4]],
                  "roots": dict(variants),
                  "load": os.getloadavg()}))

"""A rigid cell on a recorded held cell's path, imaged by a fresh camera: the compliance c that
the camera alone makes up (scenarios/results/classify.md section 4).

The recorded run's cell state (x, y, vx, vy, from just before the hold) drives a camera
(components.camera.replay) with the cell's shape replaced by a constant ellipse (D along x,
R = 5 um): any fitted c != 0 is a camera error correlated with the flow modulation.  Cases:
``D`` (the path as recorded), ``D:noblur`` (velocities zeroed: no motion blur), ``D:fixed``
(position held at its median: no shift on the pixel grid, no blur).

``python scenarios/results/classify/rigid_replay.py RUN_INDEX FIDELITY[,SEED] [KEY=VALUE...] CASE...``
(KEY=VALUE: camera parameters changed, e.g. ``shape_method=moments``, ``sigma_denoise=2``)
with the runs of results/classify/verify_water_bf60 (``cosim classify`` with save_runs).
"""
import sys
from pathlib import Path

import numpy as np

from components.camera.replay import camera_parameters, load_run, replay
from components.studies.classify import summarise

RUNS = Path("results/classify/verify_water_bf60/sweep/runs")


def main(argv):
    runs = [p for p in sorted(RUNS.iterdir()) if (p / "results.h5").is_file()]
    a, raw = load_run(runs[int(argv[0])])
    t = a["time"]
    keep = t >= 4.2                      # the runs capture at 4.35 s
    a = {k: v[keep] for k, v in a.items() if len(v) == len(t)}
    fidelity, _, seed = argv[1].partition(",")
    sets = dict(a.split("=", 1) for a in argv[2:] if "=" in a)
    sets = {k: (v if k == "shape_method" else float(v)) for k, v in sets.items()}
    params = {**camera_parameters(raw), "fidelity": fidelity, "seed": float(seed or 0), **sets}
    for case in (a for a in argv[2:] if "=" not in a):
        b = dict(a)
        D, R = float(case.split(":")[0]), 5e-6
        b["cell.a"], b["cell.b"] = np.full_like(t[keep], R * (1 + D)), np.full_like(t[keep], R * (1 - D))
        b["cell.angle"] = np.zeros_like(t[keep])
        if "noblur" in case or "fixed" in case:
            b["transport.vx"], b["transport.vy"] = 0 * b["transport.vx"], 0 * b["transport.vy"]
        if "fixed" in case:
            for k in ("transport.x", "transport.y"):
                b[k] = np.full_like(b[k], np.median(b[k]))
        f = summarise({**b, **replay(b, params)}, raw)
        print(f"{case} {argv[1]} {sets}: c_1500 {f['c_1500ms']:.3g} +- {f['c_se_1500ms']:.2g}, "
              f"c_2000 {f['c_2000ms']:.3g} +- {f['c_se_2000ms']:.2g} s, {f['n_2000ms']} frames", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])

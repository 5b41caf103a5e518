"""One missed frame at the tuned lqg rows' large q_position (e >= 28.96 1/s at 60 fps) lifts the x
filter's position sigma above sigma_lost (15 um): the tracker declares COVARIANCE.  Isolated with
the test's closed loop (tests/test_compiled_frame.py: the laws' design plant, e 10 -> 45 1/s,
misses at random, here also above 25 1/s): the same run with sigma_lost = 1 m, and with no
missed frame above 28 1/s.

    python missed_frame_covariance.py   # -> one JSON line per case
"""
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[5] / "tests"))
import test_compiled_frame as t  # noqa: E402
from components.control.design_plant import saddle_actuator_model, zoh  # noqa: E402


def run(sigma_lost, miss_above, frames=700, seed=4):
    ctl = t._controller("lqg", "one lag")
    ctl.tracker.cfg.sigma_lost = sigma_lost
    rng = np.random.default_rng(seed)
    w = np.zeros(ctl.n_w)
    w[0] = 1.0e-6
    shown, rows = w[0], []
    for k in range(frames):
        t_k = (k + 1) * t.T
        e = 10.0 * math.exp(math.log(4.5) * k / frames)
        found = float(rng.random() > 0.05 or e > miss_above)
        u = np.array([shown + 0.04e-6 * rng.standard_normal(), 0.04e-6 * rng.standard_normal(), found, t_k - t.T, e, 0.0])
        ctl.t = t_k
        ctl.sample(t_k, u)
        rows.append((k, e, found, ctl.tracker.position_sigma if ctl.tracker.kx is not None else 0.0,
                     ctl.tracker.lost, int(ctl.tracker.reason)))
        Phi, Gam = zoh(*saddle_actuator_model(e, t.G, ctl.lags), t.T)
        shown, w = w[0], Phi @ w + Gam[:, 0] * ctl.history[-1][1]
    lost = next((r for r in rows if r[4]), None)
    misses_hi = [(r[0], round(r[1], 2), r[3]) for r in rows if r[2] == 0.0 and r[1] > 28.0]
    return {"sigma_lost_m": sigma_lost, "misses_only_below_1_per_s": miss_above,
            "lost_at": None if lost is None else {"frame": lost[0], "e": lost[1], "found": lost[2],
                                                  "sigma_m": lost[3], "reason": lost[5]},
            "missed_frames_above_28_per_s (frame, e, sigma after)": misses_hi[:6]}


for case in ((15e-6, math.inf), (1.0, math.inf), (15e-6, 28.0)):
    print(json.dumps(run(*case)))

"""The strain-rate model (components.control.strain_rate_estimate) against the chip network's
own do_step + get_output path it replaces, driven by the same held flows at 60 fps in one
process: largest difference of e and the cost per call, interleaved per frame."""
import json
import time

import numpy as np

from components.control.strain_rate_estimate import StrainRateEstimator
from components.fluidics.chip import ChipNetwork

gap = ChipNetwork(name="c").p.gap_left_default
est = StrainRateEstimator({}, gap)
ref = ChipNetwork(name="reference")
rng = np.random.default_rng(0)
t, worst, top, t_new, t_old = 0.0, 0.0, 0.0, 0.0, 0.0
n = 600
for k in range(1, n + 1):
    if k % 60 == 1:
        q = rng.uniform(0.3, 1.0, 2) * 1.67e-11
        est.command(*q)
    tk = k / 60
    c0 = time.process_time()
    e = est.advance(tk)
    c1 = time.process_time()
    ref.set_inputs(dict(q_main=q[0], q_cell=q[1], gap_left=gap, gap_right=gap))
    ref.do_step(t, tk - t)
    e_ref = float(ref.get_output("strain_rate"))
    c2 = time.process_time()
    t = tk
    t_new, t_old = t_new + c1 - c0, t_old + c2 - c1
    worst, top = max(worst, abs(e - e_ref)), max(top, abs(e_ref))
print(json.dumps({"calls": n, "max_abs_diff_over_max_e": worst / top, "new_us_per_call_cpu": 1e6 * t_new / n,
                  "chip_do_step_us_per_call_cpu": 1e6 * t_old / n}))

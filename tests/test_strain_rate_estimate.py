"""The online strain-rate estimate (components.control.strain_rate_estimate) equals the chip
network's own exact step and output, driven by the same held flows."""
from __future__ import annotations

import numpy as np

from components.control.strain_rate_estimate import StrainRateEstimator
from components.fluidics.chip import ChipNetwork


def test_the_estimate_is_the_chip_networks_own_step_and_output():
    gap = ChipNetwork(name="c").p.gap_left_default
    est = StrainRateEstimator({}, gap)
    chip = ChipNetwork(name="reference")
    rng = np.random.default_rng(3)
    t, worst, top = 0.0, 0.0, 0.0
    for k in range(1, 240):
        if k % 40 == 1:                           # a new pair of commanded flows, held
            q = rng.uniform(0.2, 1.0, 2) * 1.67e-11
            est.command(*q)
        tk = k / 60 + (1e-4 if k % 7 == 0 else 0.0)   # some uneven intervals
        e = est.advance(tk)
        chip.set_inputs(dict(q_main=q[0], q_cell=q[1], gap_left=gap, gap_right=gap))
        chip.do_step(t, tk - t)
        t = tk
        ref = float(chip.get_output("strain_rate"))
        worst, top = max(worst, abs(e - ref)), max(top, abs(ref))
    assert top > 0.1
    assert worst <= 1e-9 * top

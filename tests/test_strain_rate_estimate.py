"""The online strain-rate estimate (components.control.strain_rate_estimate) equals the chip
network's own exact step and output, driven by the same held flows."""
from __future__ import annotations

import numpy as np
import pytest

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


# the main job's chip (100 mm tubing per pump, glass syringes) and its sized two-way valves, SI
CHIP = dict(width=100e-6, viscosity=1e-3, junction_distance=1.5e-3, tube_length_main=0.1, tube_length_cell=0.1,
            syringe_compliance_main=0.0, syringe_compliance_cell=0.0)
VALVE = dict(actuator="A12-17-000A", force_constant=0.2946, resistance=4.0, inductance=0.4e-3, moving_mass=3.5e-3,
             amplifier_gain=0.0341, viscosity=1e-3)
UL_MIN = 1e-9 / 60


def _bias_for_gap(q, gap):
    from scipy.optimize import brentq
    from components.valve.plant_response import Assembly, operating_point

    def mean_gap(b):
        a = Assembly(CHIP, VALVE, q, 0.0, b, True)
        return a.chip_inputs(a.unpack(operating_point(a))[1])[2] - gap
    return brentq(mean_gap, 0.3, 1.2, xtol=1e-9)


@pytest.mark.slow
def test_the_valve_chip_estimate_settles_to_the_cross_slot_steady_state():
    """Steady state, independent of the valves: e = alpha (q_main + q_cell) / (2 W^2 D)."""
    from components.control.strain_rate_estimate import ValveChipStrainRateEstimator

    est = ValveChipStrainRateEstimator(CHIP, VALVE, 0.66, 30.2e-6)
    est.command(2.0 * UL_MIN, 0.3 * UL_MIN)
    est.advance(0.0)
    est.command(3.0 * UL_MIN, 0.1 * UL_MIN)
    e = est.advance(30.0)                     # the chip's RC modes (< 2 s) settled; the gaps drift on
    assert abs(e / (est.per_flow * 3.1 * UL_MIN) - 1.0) <= 2e-3


@pytest.mark.slow
def test_the_valve_chip_estimate_follows_the_nonlinear_device_on_a_climb():
    """The 500 fps climb of the envelope (from rest: 1 s at the capture flow, e T = 0.1, then
    levels 2.05 / 3.15 / 4.83 uL/min):
    the chip and both membrane valves at the bias, their nonlinear continuous forms integrated
    by Radau, against the estimates.  The chip-only copy at the bias gap reads 6-9 % low there
    (the pressure opens the valves: lower outlet resistance, faster tubing discharge); the
    valve-chip model must stay within 2 %."""
    from scipy.integrate import solve_ivp
    from components.control.strain_rate_estimate import ValveChipStrainRateEstimator
    from components.valve.plant_response import Assembly, operating_point

    gap = 30.2e-6
    old = StrainRateEstimator(CHIP, gap)
    q_cap = 50.0 / old.per_flow
    bias = _bias_for_gap(q_cap, gap)
    new = ValveChipStrainRateEstimator(CHIP, VALVE, bias, gap)
    a = Assembly(CHIP, VALVE, q_cap, 0.0, bias, True)
    X = operating_point(a)                    # the device's start: chip at rest, tips at rest at the gap
    X[:a.nc] = 0.0
    for j in range(2):
        X[a.nc + j * a.nv + 1:a.nc + j * a.nv + 3] = (a.valves[j].p.gap_open - gap, 0.0)
    for est in (old, new):
        est.command(q_cap, 0.0)
        est.advance(0.0)
    k = ChipNetwork.output_names().index("strain_rate")
    err_old, err_new, t0 = [], [], 0.0
    for q, hold in ((q_cap, 1.0), (2.05038 * UL_MIN, 0.4), (3.14826 * UL_MIN, 0.4), (4.834 * UL_MIN, 0.6)):
        a.q = (q, 0.0)
        for est in (old, new):
            est.command(q, 0.0)
        ts = t0 + np.arange(1, int(round(hold / 2e-3)) + 1) * 2e-3
        sol = solve_ivp(lambda t, x: a.evaluate(x, 0.0)[0], (t0, ts[-1]), X, method="Radau", t_eval=ts,
                        rtol=1e-8, atol=1e-12)
        for j, t in enumerate(sol.t):
            xc, xv = a.unpack(sol.y[:, j])
            e_true = float(a.chip.outputs(0.0, xc, a.chip_inputs(xv))[k])
            e_old, e_new = old.advance(t), new.advance(t)
            if t > 1.0:                       # the climb
                err_old.append(e_old / e_true - 1.0)
                err_new.append(e_new / e_true - 1.0)
        X, t0 = sol.y[:, -1], ts[-1]
    assert min(err_old) <= -0.06              # the chip-only copy's bias on this climb
    assert max(np.abs(err_new)) <= 0.02


def test_the_model_gap_is_the_valves_own_gap_output_along_a_step():
    """The gap G follows (read from the tip positions by the valve's gap law) equals the mean of
    the model valves' full ``outputs`` gap (Assembly.chip_inputs) at every frame of a flow step,
    where the tips move (the chamber pressure rises)."""
    from components.control.strain_rate_estimate import ValveChipStrainRateEstimator

    est = ValveChipStrainRateEstimator(CHIP, VALVE, 0.66, 30.2e-6)
    est.command(2.0 * UL_MIN, 0.3 * UL_MIN)
    est.start()
    est.command(6.0 * UL_MIN, 0.3 * UL_MIN)
    gaps = []
    for k in range(1, 61):
        est.advance(k / 60)
        asm = est.asm
        ref = float(np.mean(asm.chip_inputs(asm.unpack(est._state())[1])[2:4]))
        assert est.gap == pytest.approx(ref, rel=1e-13, abs=0.0)
        gaps.append(ref)
    assert max(gaps) - min(gaps) > 1e-9            # the tips moved: the test sees the motion

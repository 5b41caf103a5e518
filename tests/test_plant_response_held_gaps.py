"""The hold's operating point of the two-way plant (components.valve.plant_response.held_gap_point).

At held gaps every faster mode is relaxed (the chip's pressures, coil currents and tip
velocities balance) while the positions stay; at the static balance's own gap it is the
static operating point, so the linearisations agree there.
"""
import numpy as np
import pytest

from components.valve.plant_response import TWO_WAY_SIZED_VALVE, Assembly, held_gap_point, linearise

pytestmark = pytest.mark.slow          # 2-5 s each under load (several linearisations)

CHIP = {"width": 100e-6}
BIAS = 0.661
Q_FIRST, Q_HIGH = 0.5e-9 / 60, 1.0e-9 / 60


def test_at_the_balance_gap_the_hold_is_the_static_operating_point():
    static = linearise(CHIP, TWO_WAY_SIZED_VALVE, q_main=Q_FIRST, bias=BIAS)
    held = linearise(CHIP, TWO_WAY_SIZED_VALVE, q_main=Q_FIRST, bias=BIAS, held_gap=static.operating["gap_left"])
    assert held.frequency_response([10.0])[0, 0].real == pytest.approx(
        static.frequency_response([10.0])[0, 0].real, rel=1e-6)


def test_at_held_gaps_the_fast_modes_balance_and_the_tip_drifts_towards_the_new_balance():
    g = linearise(CHIP, TWO_WAY_SIZED_VALVE, q_main=Q_FIRST, bias=BIAS).operating["gap_left"]
    static_high = linearise(CHIP, TWO_WAY_SIZED_VALVE, q_main=Q_HIGH, bias=BIAS)
    asm = Assembly(CHIP, TWO_WAY_SIZED_VALVE, Q_HIGH, 0.0, BIAS, True)
    X = held_gap_point(asm, g)
    dX = asm.evaluate(X, 0.0)[0]
    pos = [asm.nc + 1, asm.nc + asm.nv + 1]
    v = X[[asm.nc + 2, asm.nc + asm.nv + 2]]
    assert np.allclose(asm.valves[0].p.gap_open - X[pos], g, rtol=1e-12)
    assert np.allclose(dX[pos], v, rtol=1e-9)                         # dx/dt = v
    fast = np.delete(dX, pos)
    assert np.abs(fast[:asm.nc]).max() < 1e-6 * np.abs(X[:asm.nc]).max()   # chip pressures steady
    # the gap opens towards the higher flow's larger balance gap, at g_bal - g over tau
    assert static_high.operating["gap_left"] > g
    tau = static_high.slowest_time_constant()
    rate = (static_high.operating["gap_left"] - g) / tau
    assert -v[0] == pytest.approx(rate, rel=0.3)                      # x = gap_open - gap falls

"""The LQG schedule between its rows: what the controller runs at an e between two tuned rows.

The controller interpolates (u_ref, q_bias, q_position) in log e.  Two rows tuned on
different branches (the two-way plant's 21.4 and 34.8 1/s rows of the issue-16 tuning)
interpolate at 25.1 1/s to a loop that the true gain 0.7 x the model's destabilises, while
each row alone is robust: the tuner must check and refine between rows.  The radius comes
from the closed loop's eigenvalues (plant, filter and predictor law as one linear map).
"""
import math
from pathlib import Path

import pytest
import yaml

from components.control.design_plant import PlantDesign, gain_schedule
from components.control.tuning import GAIN_FACTORS, interpolated_radius, schedule_row_at

ROOT = Path(__file__).resolve().parents[1]
# design inputs: the commissioned two-way plant (hold_and_ramp, 60 fps) and two tuned rows
DESIGN = PlantDesign(frame_period=1 / 60, latency=1 / 60, tau_valve=1.01847e-4, tau_hydraulic=0.0,
                     sigma_meas=3e-7, q_position=1e-12, q_bias=1e-11)
G_ROWS = [dict(strain_rate=15.18875, plant_gain=-2.21507e-4), dict(strain_rate=25.63404, plant_gain=-1.45854e-4),
          dict(strain_rate=43.26253, plant_gain=-9.50535e-5)]
ROWS = [dict(strain_rate=21.3782, u_ref=0.0010909, q_bias=1.2005e-11, q_position=1.0005e-12),
        dict(strain_rate=34.7528, u_ref=0.057573, q_bias=1.6509e-11, q_position=1e-4)]


def _at(e, rows=G_ROWS):
    return DESIGN.with_(strain_rate=e, plant_gain=gain_schedule(rows, -1.87e-4)(e))


def test_the_schedule_interpolates_in_log_e_and_clamps():
    u, qb, qp = schedule_row_at(ROWS, math.sqrt(21.3782 * 34.7528))
    assert math.isclose(u, math.sqrt(0.0010909 * 0.057573), rel_tol=1e-9)
    assert math.isclose(qp, math.sqrt(1.0005e-12 * 1e-4), rel_tol=1e-9)
    for got, want in zip(schedule_row_at(ROWS, 5.0) + schedule_row_at(ROWS, 100.0)[:1],
                         (0.0010909, 1.2005e-11, 1.0005e-12, 0.057573)):
        assert math.isclose(got, want, rel_tol=1e-12)


def test_two_robust_rows_interpolate_to_a_loop_the_low_gain_case_destabilises():
    for row in ROWS:                      # each row at its own e: stable for every gain factor
        assert max(interpolated_radius(_at(row["strain_rate"]), ROWS, f) for f in GAIN_FACTORS) < 1.0
    between = _at(25.1)
    assert interpolated_radius(between, ROWS, 1.0) < 1.0
    assert interpolated_radius(between, ROWS, 0.7) > 1.0


@pytest.mark.xfail(strict=True, reason="known defect: the committed schedule's rows at 21.03 and 23.75 1/s are on "
                   "different design branches (u_ref 0.00024 vs 0.043 V); their midpoint 22.35 1/s is unstable for the "
                   "design factor 0.6 (radius 1.026; stable for 0.7-1.3, 0.9825), and midpoint refinement does not "
                   "converge across a branch switch (23.57/23.75 1/s still 1.031): no interpolation across branches "
                   "is the fix (scenarios/results/envelope.md)")
def test_the_committed_schedule_is_stable_for_every_gain_factor_between_its_rows():
    tun = yaml.safe_load((ROOT / "scenarios/tuned/hold_and_ramp.yaml").read_text())
    rows = sorted(tun["controller"]["lqg_schedule"], key=lambda r: r["strain_rate"])
    g = gain_schedule(tun["plant_gain_schedule"], tun["design"]["plant_gain"])
    for lo, hi in zip(rows[:-1], rows[1:]):
        e = math.sqrt(lo["strain_rate"] * hi["strain_rate"])
        d = DESIGN.with_(strain_rate=e, plant_gain=g(e))
        worst = max(interpolated_radius(d, rows, f) for f in tun["gain_factors"])
        assert worst < 1.0, f"e = {e:.2f} 1/s: worst radius {worst:.4f}"

"""The LQG schedule between its rows: what the controller runs at an e between two tuned rows.

The controller applies (u_ref, q_bias, q_position) as ``schedule_row_at`` gives them:
log-interpolated between rows of one design branch, the nearer row between rows of
different branches.  Two rows tuned on different branches (the two-way plant's 21.4 and
34.8 1/s rows of the issue-16 tuning) interpolate at 25.1 1/s to a loop that the true gain
0.7 x the model's destabilises, while each row alone is robust.  The radius comes from the
closed loop's eigenvalues (plant, filter and predictor law as one linear map).
"""
import math
from pathlib import Path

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


SAME_BRANCH = [dict(strain_rate=10.1463, u_ref=0.00015789, q_bias=2.762e-05, q_position=4.4175e-06),
               dict(strain_rate=16.494, u_ref=0.00021925, q_bias=2.4582e-05, q_position=6.3316e-06)]


def _log_interpolated(rows, e):
    """The three parameters linear in log e between the two rows (independent of the code)."""
    lo, hi = rows
    s = math.log(e / lo["strain_rate"]) / math.log(hi["strain_rate"] / lo["strain_rate"])
    return tuple(lo[k] ** (1 - s) * hi[k] ** s for k in ("u_ref", "q_bias", "q_position"))


def test_rows_of_one_branch_interpolate_in_log_e_and_the_ends_clamp():
    e = 13.0
    for got, want in zip(schedule_row_at(SAME_BRANCH, e), _log_interpolated(SAME_BRANCH, e)):
        assert math.isclose(got, want, rel_tol=1e-9)
    for got, want in zip(schedule_row_at(ROWS, 5.0) + schedule_row_at(ROWS, 100.0)[:1],
                         (0.0010909, 1.2005e-11, 1.0005e-12, 0.057573)):
        assert math.isclose(got, want, rel_tol=1e-12)


def test_rows_of_different_branches_switch_at_the_log_midpoint():
    mid = math.sqrt(21.3782 * 34.7528)
    lower = tuple(ROWS[0][k] for k in ("u_ref", "q_bias", "q_position"))
    upper = tuple(ROWS[1][k] for k in ("u_ref", "q_bias", "q_position"))
    assert schedule_row_at(ROWS, mid * 0.999) == lower
    assert schedule_row_at(ROWS, mid * 1.001) == upper


def test_two_robust_rows_of_different_branches_are_not_interpolated_into_an_unstable_loop():
    for row in ROWS:                      # each row at its own e: stable for every gain factor
        assert max(interpolated_radius(_at(row["strain_rate"]), ROWS, f) for f in GAIN_FACTORS) < 1.0
    between = _at(25.1)
    # interpolated, the 0.7 case is unstable there (the defect) ...
    u_ref, q_bias, q_position = _log_interpolated(ROWS, 25.1)
    interpolated = [dict(strain_rate=25.1, u_ref=u_ref, q_bias=q_bias, q_position=q_position)]
    assert interpolated_radius(between, interpolated, 0.7) > 1.0
    # ... the nearer row (the lower one) is stable for every gain factor
    assert max(interpolated_radius(between, ROWS, f) for f in GAIN_FACTORS) < 1.0


def test_the_committed_schedule_is_stable_for_every_gain_factor_between_its_rows():
    tun = yaml.safe_load((ROOT / "scenarios/tuned/hold_and_ramp.yaml").read_text())
    rows = sorted(tun["controller"]["lqg_schedule"], key=lambda r: r["strain_rate"])
    g = gain_schedule(tun["plant_gain_schedule"], tun["design"]["plant_gain"])
    for lo, hi in zip(rows[:-1], rows[1:]):
        for s in (0.25, 0.5 - 1e-6, 0.5 + 1e-6, 0.75):   # both sides of a switch at the midpoint
            e = lo["strain_rate"] ** (1 - s) * hi["strain_rate"] ** s
            d = DESIGN.with_(strain_rate=e, plant_gain=g(e))
            worst = max(interpolated_radius(d, rows, f) for f in tun["gain_factors"])
            assert worst < 1.0, f"e = {e:.2f} 1/s: worst radius {worst:.4f}"


def test_the_lqg_tuner_keeps_the_robust_laws_keys_of_the_tuned_file(tmp_path):
    from components.control.tuning import _keep_robust_keys

    out = tmp_path / "tuned.yaml"
    robust = {"robust_schedules": {"60": [{"strain_rate": 30.0}]}, "robust_above": {"60": 30.0}}
    out.write_text(yaml.safe_dump({"controller": dict(lqg_schedule=[1], **robust),
                                   "limits": {"lqg_max_strain_rate": 1.0, "robust_max_strain_rate": {"60": 50.7}}}))
    new = {"controller": {"lqg_schedule": [2]}, "limits": {"lqg_max_strain_rate": 2.0}}
    _keep_robust_keys(out, new)
    assert new["controller"] == dict(lqg_schedule=[2], **robust)
    assert new["limits"] == {"lqg_max_strain_rate": 2.0, "robust_max_strain_rate": {"60": 50.7}}

"""cosim envelope: bad input is refused before any run; the robust LQG tuner's margins hold."""
from pathlib import Path

import pytest

from components.control.design_plant import PlantDesign, closed_loop_matrix, lqg_gain, spectral_radius
from components.control.tuning import tune_lqg
from cosim.cli import main

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("args, key", [(["--fps", "60,x"], "--fps"), (["--laws", "mpc"], "--laws"),
                                       (["--gain-factors", "-1"], "--gain-factors"),
                                       (["--set", "components.nope.parameters.x=1"], "components.nope")])
def test_bad_input_exits_2_naming_the_key_and_writes_nothing(tmp_path, capsys, args, key):
    out = tmp_path / "env"
    rc = main(["envelope", str(ROOT / "scenarios" / "hold_and_ramp.yaml"), "--out", str(out), *args])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert key in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_tuned_lqg_is_stable_for_every_gain_factor_and_reports_true_margins():
    d = PlantDesign(strain_rate=20.0, plant_gain=-215e-6, tau_valve=3e-3, tau_hydraulic=1e-3)
    r = tune_lqg(d, delta_max=0.15, starts=1)
    assert r["radius"] < 1.0
    lo, hi = r["gain_margin"]
    assert lo < 0.7 and hi > 1.3
    # the margins independently: rebuild the loop from the returned design (um units)
    um = d.with_(plant_gain=-215.0, sigma_meas=0.3, q_position=1.0, q_bias=10.0)
    dk = um.with_(q_bias=r["q_bias"] * 1e12, q_position=r["q_position"] * 1e12)
    K = lqg_gain(um, x_weight=1.0, u_weight=1.0 / r["u_ref"] ** 2)
    rad = lambda f: spectral_radius(closed_loop_matrix(um, "lqg", None, f, lqr_K=K, kalman_design=dk))
    assert rad(0.98 * lo) > 1.0 > rad(1.02 * lo) and rad(0.98 * hi) < 1.0 < rad(1.02 * hi)


def _first_frame(e, T, tau, h=None):
    """x(T) of the saddle dx/dt = e (x - xs) after a unit command step at 0 through a lag tau,
    xs exact (h None) or a straight line over each interval h (the transport's coupling)."""
    import math

    from scipy.integrate import quad

    exact = lambda s: 1.0 - math.exp(-s / tau)
    if h is None:
        xs = exact
    else:
        def xs(s):
            k = math.floor(s / h)
            return exact(k * h) + (exact((k + 1) * h) - exact(k * h)) * (s / h - k)
    return quad(lambda s: math.exp(e * (T - s)) * xs(s), 0.0, T, limit=400, points=[i * T / 40 for i in range(41)])[0]


def test_high_fps_master_step_keeps_the_first_frame_of_a_command_step():
    """Above 60 fps the envelope's runs step the master at HIGH_FPS_MASTER_STEP: the cell
    transport (a co-simulation component, xs a straight line over each communication interval)
    then integrates the first frame after a command step through the valve's 0.1 ms lag within
    12 % of the exact response at the 500 / 1000 fps targets (e T 0.7 / 0.6); over the 1 ms
    the DAC bounds the interval to, 1000 fps keeps about half of it."""
    from argparse import Namespace

    from components.control.envelope import HIGH_FPS_MASTER_STEP, Plan

    plan = Plan.__new__(Plan)
    plan.args = Namespace(capture_eT=0.1, steps=3, step_hold=0.4, capture_budget=3.0, hold=5.0, camera="render",
                          junction_distance="1.5 mm", set=[])
    plan.ctl, plan.cam, plan.per_flow = "controller", "camera", 1.0
    for fps, eT in ((500.0, 0.7), (1000.0, 0.6)):
        ov = plan.overrides(fps, "lqg", eT * fps, 1.0)
        step = [o for o in ov if o.startswith("master.step=")]
        assert step == [f"master.step={HIGH_FPS_MASTER_STEP * 1e3:g} ms"]
        T, e = 1.0 / fps, eT * fps
        ratio = _first_frame(e, T, 1e-4, HIGH_FPS_MASTER_STEP) / _first_frame(e, T, 1e-4)
        assert 0.88 < ratio < 1.0, (fps, ratio)
    assert _first_frame(600.0, 1e-3, 1e-4, 1e-3) / _first_frame(600.0, 1e-3, 1e-4) < 0.6
    assert not [o for o in plan.overrides(60.0, "lqg", 30.0, 1.0) if o.startswith("master.")]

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


def test_high_fps_runs_keep_the_co_integrated_transport():
    """A co-simulated cell transport (xs a straight line over each communication interval)
    keeps less than 0.6 of the first frame after a command step through the valve's 0.1 ms lag
    at 1000 fps over the 1 ms DAC interval, within 12 % with 0.25 ms; so the envelope's runs
    keep the main job's master, whose hybrid block integrates the transport with the valves
    (no ``co_simulate``), and set no master step of their own at any frame rate."""
    from argparse import Namespace

    import yaml

    from components.control.envelope import Plan

    assert _first_frame(600.0, 1e-3, 1e-4, 1e-3) / _first_frame(600.0, 1e-3, 1e-4) < 0.6
    assert _first_frame(600.0, 1e-3, 1e-4, 0.25e-3) / _first_frame(600.0, 1e-3, 1e-4) > 0.88
    master = yaml.safe_load((ROOT / "scenarios" / "hold_and_ramp.yaml").read_text())["master"]
    assert master["type"] == "hybrid" and "transport" not in (master.get("co_simulate") or [])
    plan = Plan.__new__(Plan)
    plan.args = Namespace(capture_eT=0.1, steps=3, step_hold=0.4, capture_budget=3.0, hold=5.0, camera="render",
                          junction_distance="1.5 mm", set=[])
    plan.ctl, plan.cam, plan.per_flow = "controller", "camera", 1.0
    for fps in (60.0, 500.0, 1000.0):
        assert not [o for o in plan.overrides(fps, "lqg", 0.6 * fps, 1.0) if o.startswith("master.")]


@pytest.mark.slow
def test_the_envelope_bounds_include_the_lti_ceiling_for_the_gain_cases(tmp_path):
    """theory_bounds on the scenario's design model (0.1 ms valve, one frame of latency):
    the ceiling for the gain ratio 1.3/0.7 is the delayed saddle's e T = atanh(sqrt(0.7/1.3))
    (the valve's sampling zero lies inside the circle), above the tuned LQG's limit; the
    plot draws it (slow: the scenario is commissioned, 45 s at load 6)."""
    import math

    from components.control.envelope import _tuned_limits, plot, theory_bounds

    scenario = ROOT / "scenarios" / "hold_and_ramp.yaml"
    b = theory_bounds(scenario, [60.0], 0.15, tuned=_tuned_limits(scenario, "scenarios/tuned/hold_and_ramp.yaml"))
    row = b["60"]
    assert row["lti_gain_robust"] / 60.0 == pytest.approx(math.atanh(math.sqrt(0.7 / 1.3)), rel=1e-3)
    assert row["lqg_linear_robust"] < row["lti_gain_robust"]
    result = {"scenario": str(scenario), "camera": "render", "hold_s": 5.0, "steps": 3, "fps": {}, "bounds": b}
    plot(result, tmp_path / "e.png")
    assert (tmp_path / "e.png").stat().st_size > 10_000


def test_the_nominal_gain_envelope_reads_the_case_of_gain_factor_one():
    """A point whose 0.7 case ran first (and alone) says nothing about the nominal gain."""
    from components.control.envelope import nominal_max

    case = lambda f, ok: dict(gain_factor=f, status="completed_ramp" if ok else "lost", levels_completed=3 if ok else 1,
                              run_status="ok")
    points = [dict(e_per_s=100.0, cases=[case(0.7, True), case(1.0, True), case(1.3, True)]),
              dict(e_per_s=150.0, cases=[case(0.7, True)]),
              dict(e_per_s=200.0, cases=[case(1.0, False)])]
    assert nominal_max(points, 3) == 100.0
    points[1]["cases"].append(case(1.0, True))
    assert nominal_max(points, 3) == 150.0


def _auto_plan(reach):
    """A Plan with the default (auto) capture e T and steps whose commissioning can bias the
    valves for a first level up to ``reach`` [1/s]: the commissioning's one-level set-up (seconds
    per call) replaced by that rule, so the choice of steps is tested on its own."""
    from argparse import Namespace

    from components.control.envelope import Plan

    plan = Plan.__new__(Plan)
    plan.args = Namespace(capture_eT=None, steps=None, capture_budget=None)
    plan._reach, plan._bias_ok = {}, {}
    plan._biasable = lambda fps, e: e <= reach
    return plan


@pytest.mark.parametrize("fps, e", [(15.0, 12.0), (60.0, 60.0), (500.0, 404.6), (1000.0, 740.0), (1000.0, 1000.0)])
def test_auto_steps_are_the_fewest_whose_first_step_the_valves_can_be_biased_for(fps, e):
    """Issue 16: `cosim envelope` chooses the capture e T and the climb per frame rate (the
    old defaults, e T 0.3 and 3 steps, refused 500 and 1000 fps at set-up): the first step is
    within 0.92x the highest biasable first level, and one step fewer would not be."""
    from components.control.envelope import FIRST_STEP_MARGIN, MIN_STEPS

    reach = 164.58
    plan = _auto_plan(reach)
    e_cap = plan.capture_eT(fps) * fps
    assert plan.capture_eT(fps) == (0.3 if fps <= 60 else 0.1)
    assert plan.capture_budget(fps) == (8.0 if fps == 15.0 else 3.0)
    n = plan.steps(fps, e)
    first = lambda k: e_cap * (e / e_cap) ** (1.0 / k)
    assert n >= MIN_STEPS and first(n) <= FIRST_STEP_MARGIN * reach * (1 + 1e-6)
    assert n == MIN_STEPS or first(n - 1) > FIRST_STEP_MARGIN * reach
    if n > MIN_STEPS:                     # the bisection ran: it finds the reach to its 1 %
        assert abs(plan.first_level_reach(fps) / reach - 1.0) < 0.011
    plan.args.steps, plan.args.capture_eT = 4, 0.2
    assert plan.steps(fps, e) == 4 and plan.capture_eT(fps) == 0.2


def test_auto_steps_refuse_a_capture_above_the_biasable_first_level():
    from cosim.errors import ScenarioError

    plan = _auto_plan(40.0)
    with pytest.raises(ScenarioError, match="--capture-eT"):
        plan.steps(1000.0, 800.0)          # capture at 100 1/s, above 0.92 x 40 1/s


def test_the_bracket_is_about_the_tuned_limit_where_the_device_rows_fell():
    """The device's rows (session 12) fell at 0.94-1.03x the tuned linear limit: the default
    bracket 0.85-1.1x puts one round's two points (0.93x, 1.01x) about them; a law without a
    tuned limit gets [capture e, top_eT / T]."""
    from argparse import Namespace

    from components.control.envelope import Plan

    plan = Plan.__new__(Plan)
    plan.args = Namespace(capture_eT=None, steps=None, bracket=None, top_eT=1.0)
    plan.tuned = {"robust": {"60": 50.682, "500": 392.222}, "lqg": 34.753 / 60.0}
    for fps, law, limit, row in ((60.0, "scheduled", 50.682, 49.31), (500.0, "scheduled", 392.222, 404.588),
                                 (60.0, "lqg", 34.753, 34.99)):
        lo, hi = plan.bracket(fps, law)
        assert lo < row < hi and abs(lo / limit - 0.85) < 1e-12 and abs(hi / limit - 1.1) < 1e-12
    assert plan.bracket(60.0, "pid") == (18.0, 60.0)

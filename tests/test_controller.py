"""The controller: delay discretisation, Jury limits, tuned-gain stability, closed loops, supervisor."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from components.control.controller import TrackerController, interpolate_schedule
from components.control.tuning import RobustPID, fixed_gain_limit, simulate_linear_loop, tune_pid_casadi
from components.control.design_plant import (PIDGains, PlantDesign, closed_loop_matrix, delay_augmented,
                                     jury_stable, saddle_actuator_model, spectral_radius)
from components.control.supervisor import Phase
from components.control.tracker import LossReason

T = 1.0 / 60.0
G = 20e-6


def test_delay_discretisation_matches_a_fine_simulation():
    # fractional delay d = 1.4 T over the saddle + two lags, against an ODE solve
    e, d = 15.0, 1.4 * T
    A, B = saddle_actuator_model(e, G, (2e-3, 5e-3))
    m = int(d // T)
    F, Gu = delay_augmented(A, B, T, m, d - m * T)
    u = [0.3, -0.5, 0.8, 0.1, -0.2]
    cmd = lambda t: u[int(math.floor(t / T))] if t >= 0 else 0.0
    z = np.zeros(F.shape[0])
    z[0] = 1e-6
    w0 = z[:3].copy()
    for k in range(len(u) - 1):
        z = F @ z + Gu[:, 0] * u[k]
    # continuous: state sampled at the exposure instants t_k - d, command changes at t_k
    t0, t1 = -d, (len(u) - 1) * T - d
    knots = sorted({t0, t1, *[k * T for k in range(len(u)) if t0 < k * T < t1]})
    w = w0
    for a, b in zip(knots[:-1], knots[1:]):
        uu = cmd(0.5 * (a + b))
        w = solve_ivp(lambda t, x: A @ x + B[:, 0] * uu, (a, b), w, rtol=1e-12, atol=1e-18).y[:, -1]
    np.testing.assert_allclose(z[:3], w, rtol=1e-7, atol=1e-15)


def test_p_control_with_one_frame_delay_holds_only_below_et_ln2():
    # Jury on z^2 - a z + (a-1) kp: stable iff 1 < kp < 1/(a-1); exists iff e T < ln 2
    for eT in (0.3, 0.6, 0.68, 0.7, 0.9):
        e = eT / T
        a = math.exp(eT)
        d = PlantDesign(strain_rate=e, tau_valve=0.0, tau_hydraulic=0.0, sigma_meas=1e-10)
        kps = list(np.linspace(0.53, 4.03, 15))
        if a < 2.0:
            kps.append(0.5 * (1.0 + 1.0 / (a - 1.0)))     # the middle of the window
        by_eig = [spectral_radius(closed_loop_matrix(d, "pid", PIDGains(kp))) < 1.0 for kp in kps]
        by_jury = [jury_stable([1.0, -a, (a - 1.0) * kp]) for kp in kps]
        assert by_eig == by_jury
        assert any(by_jury) == (eT < math.log(2.0))
    assert not any(jury_stable([1.0, -math.exp(0.7), (math.exp(0.7) - 1) * kp]) for kp in np.linspace(0.5, 4, 200))


def test_jury_agrees_with_roots():
    rng = np.random.default_rng(1)
    for _ in range(200):
        c = np.concatenate([[1.0], rng.uniform(-1.5, 1.5, 4)])
        assert jury_stable(c) == bool(np.max(np.abs(np.roots(c))) < 1.0)


@pytest.fixture(scope="module")
def tuned():
    design = PlantDesign(strain_rate=10.0)
    gains, info = tune_pid_casadi(design)
    return design, gains, info


def test_tuned_pid_is_robustly_stable_at_the_design_strain_rate(tuned):
    design, gains, info = tuned
    rob = RobustPID(design)
    assert rob.radius((gains.kp, gains.ki, gains.kd)) < 1.0
    # the same by Jury on the characteristic polynomial of the nominal loop
    M = closed_loop_matrix(design, "pid", gains)
    assert jury_stable(np.real(np.poly(M)))


def test_tuned_pid_goes_unstable_beyond_its_predicted_limit(tuned):
    design, gains, _ = tuned
    e_lim = fixed_gain_limit(design, gains, design.strain_rate, 20.0 * design.strain_rate, scheduled=False)
    frozen = lambda e: PIDGains(gains.kp, gains.ki * design.strain_rate / e, gains.kd * e / design.strain_rate)
    rad = lambda e: spectral_radius(closed_loop_matrix(design.with_(strain_rate=e), "pid", frozen(e)))
    assert rad(0.97 * e_lim) < 1.0 < rad(1.03 * e_lim)
    assert not jury_stable(np.real(np.poly(closed_loop_matrix(design.with_(strain_rate=1.03 * e_lim), "pid",
                                                               frozen(1.03 * e_lim)))))


def _controller(law, **kw):
    base = dict(law=law, frame_rate=60.0, latency=T, plant_gain=G, fill_time=0.0, inject_time=0.0,
                hold_time=0.5, levels=[{"q": "2 uL/min", "hold": "100 s"}])
    base.update(kw)
    return TrackerController(name="ctl", **base)


@pytest.mark.parametrize("law", ["pid", "lqr"])
def test_closed_loop_holds_the_cell_near_the_stagnation_point(law):
    e = 10.0
    r = simulate_linear_loop(_controller(law), e, 4.0, plant_gain=G, x0=2e-6, offset=3e-6, seed=3)
    assert not r["lost"].any()
    held = r["t"] > 1.5
    rms = float(np.sqrt(np.mean(r["x"][held] ** 2)))
    assert rms < 1.0e-6                     # far below one cell radius (5 um)
    assert r["phase"][-1] == Phase.RAMP


def test_without_control_the_cell_is_lost_and_reported():
    r = simulate_linear_loop(_controller("off"), 10.0, 3.0, plant_gain=G, x0=2e-6)
    assert r["lost"][-1] == 1.0 and r["phase"][-1] == Phase.LOST
    assert r["loss_reason"][-1] in (LossReason.POSITION_ERROR, LossReason.FIELD_OF_VIEW)


def test_stop_when_decided_ends_the_run_one_frame_after_the_loss():
    from cosim.component import SimulationTerminated
    ctl = _controller("off", stop_when_decided=1)
    with pytest.raises(SimulationTerminated, match="LOST") as exc:
        simulate_linear_loop(ctl, 10.0, 3.0, plant_gain=G, x0=2e-6)
    assert ctl.get_output("lost") == 1.0
    assert exc.value.time == pytest.approx(ctl.get_output("loss_time") + T, abs=1e-9)


def test_supervisor_reports_leaving_the_field_of_view_without_crashing():
    ctl = _controller("off", max_position_error=1.0, sigma_lost=1.0, max_misses=1000, fov_half_x=30e-6)
    r = simulate_linear_loop(ctl, 10.0, 3.0, plant_gain=G, x0=2e-6)
    assert r["phase"][-1] == Phase.LOST
    assert r["loss_reason"][-1] == LossReason.FIELD_OF_VIEW
    assert ctl.get_output("loss_time") > 0.0 and ctl.get_output("loss_strain_rate") == 10.0


def test_a_too_fast_flow_at_60_fps_loses_the_cell():
    # far beyond the 60 fps limit: the controlled loop cannot hold the cell either
    r = simulate_linear_loop(_controller("pid"), 80.0, 3.0, plant_gain=G, x0=1e-6)
    assert r["lost"][-1] == 1.0


def test_run_is_deterministic_for_a_seed():
    a = simulate_linear_loop(_controller("pid"), 10.0, 1.5, plant_gain=G, seed=7)
    b = simulate_linear_loop(_controller("pid"), 10.0, 1.5, plant_gain=G, seed=7)
    c = simulate_linear_loop(_controller("pid"), 10.0, 1.5, plant_gain=G, seed=8)
    np.testing.assert_array_equal(a["x"], b["x"])
    assert not np.array_equal(a["x"], c["x"])


def test_anti_windup_keeps_the_integral_bounded_under_saturation():
    ctl = _controller("pid", delta_max=0.05)
    r = simulate_linear_loop(ctl, 10.0, 2.0, plant_gain=G, x0=1e-6, offset=3e-6)
    # the offset needs 0.15 V > delta_max: the command saturates; back-calculation keeps I
    # at the value where the unsaturated command is near the limit
    kp, ki, kd = interpolate_schedule(ctl._schedule, 10.0)
    assert np.all(np.abs(r["delta"]) <= 0.05 + 1e-12)
    assert abs(ki * 10.0 * ctl.integral / G) < 10 * 0.05 + abs(kp * ctl.get_output("x_est") / G) + 1.0


def test_schedule_interpolates_in_log_strain_rate():
    sched = [{"strain_rate": 1.0, "kp": 1.0, "ki": 0.0, "kd": 0.0},
             {"strain_rate": 100.0, "kp": 3.0, "ki": 0.2, "kd": 1.0}]
    assert interpolate_schedule(sched, 10.0) == pytest.approx((2.0, 0.1, 0.5))
    assert interpolate_schedule(sched, 1000.0) == pytest.approx((3.0, 0.2, 1.0))


def test_second_order_valve_discretisation_matches_an_ode_solve():
    # saddle + second-order valve (a'' + 2 zeta wn a' + wn^2 a = wn^2 u) + hydraulic lag,
    # exact ZOH step against an independent ODE solve of the physical form, to 1e-9
    from components.control.design_plant import actuator_equilibrium, actuator_states, zoh
    e, fn, zeta, tau_h, Tk = 120.0, 64.3, 0.25, 1e-3, 1e-3
    d = PlantDesign(strain_rate=e, plant_gain=-215e-6, tau_valve=3e-3, tau_hydraulic=tau_h,
                    valve_fn=fn, valve_zeta=zeta)
    lags = d.lags
    assert actuator_states(lags) == 3
    np.testing.assert_array_equal(actuator_equilibrium(lags), [0.0, 1.0, 1.0])
    A, B = saddle_actuator_model(e, d.plant_gain, lags)
    Phi, Gam = zoh(A, B, Tk)
    wn = 2.0 * math.pi * fn
    u_seq = [0.01, -0.02, 0.015, 0.0, 0.03]
    z = np.array([1e-6, 0.0, 0.0, 0.0])           # (x, a'/wn, a, a_h)
    y = np.array([1e-6, 0.0, 0.0, 0.0])           # (x, a, a', a_h) for the ODE
    for uu in u_seq:
        z = Phi @ z + Gam[:, 0] * uu

        def f(t, s, uu=uu):
            x, a, ad, ah = s
            return [e * x - e * d.plant_gain * ah, ad,
                    wn ** 2 * (uu - a) - 2.0 * zeta * wn * ad, (a - ah) / tau_h]
        y = solve_ivp(f, (0.0, Tk), y, method="DOP853", rtol=1e-13, atol=1e-20).y[:, -1]
        mapped = np.array([y[0], y[2] / wn, y[1], y[3]])
        scale = np.array([1e-6, 0.03, 0.03, 0.03])
        np.testing.assert_allclose(z / scale, mapped / scale, rtol=0, atol=1e-9)


def test_the_predictor_history_holds_the_differential_the_valves_apply():
    """With the bias 7 mV under the valves' command ceiling, a differential of +-0.1 V clips one
    valve: the pair applies clip(b + d/2) - clip(b - d/2) (0.057 V for +0.1 V: 0.95 - 0.893), which
    is what must enter the history; where no valve clips the command itself does, bit for bit; a
    dual valve (bias 0, wide pair range) is clipped at +-command_max_dual around dual_bias."""
    c = _controller("lqg", bias_command=0.943, command_min=0.0, command_max=0.95, delta_max=0.15)
    assert c._applied(0.1) == pytest.approx(0.95 - (0.943 - 0.05), abs=1e-15)
    assert c._applied(-0.1) == pytest.approx((0.943 - 0.05) - 0.95, abs=1e-15)
    assert c._applied(0.013) == 0.013 and c._applied(-0.0123456789) == -0.0123456789
    d = _controller("lqg", bias_command=0.0, command_min=-1.0, command_max=1.0, dual_bias=0.04,
                    command_max_dual=0.1, delta_max=0.15)
    assert d._applied(0.1) == pytest.approx(0.06, abs=1e-15)
    assert d._applied(-0.1) == -0.1
    c = _controller("lqg", bias_command=0.943, command_min=0.0, command_max=0.95, delta_max=0.15)
    simulate_linear_loop(c, 10.0, 1.0, plant_gain=G, x0=2e-6, offset=3e-6, seed=3)
    recorded = [d for _, d in c.history[1:]]            # the law saturates at -delta_max here
    assert min(recorded) == pytest.approx(c._applied(-0.15), abs=1e-15)
    assert max(abs(d) for d in recorded) <= c._applied(0.15) + 1e-15

"""ChipNetwork and Tubing: conservation, analytic RC, steady state by hand, stability, signs."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from components.fluidics import hydraulics as hy
from components.fluidics.chip import ChipNetwork
from components.fluidics.tubing import Tubing

UL_MIN = 1e-9 / 60
MU = 1e-3


def ramp_run(chip, t_end, dts, q_of_t, gaps_of_t=None):
    t, k = 0.0, 0
    while t < t_end - 1e-12:
        dt = min(dts[k % len(dts)], t_end - t)
        qm, qc = q_of_t(t)
        qm1, qc1 = q_of_t(t + dt)
        ins = {"q_main": qm, "q_cell": qc}
        if gaps_of_t is not None:
            ins["gap_left"], ins["gap_right"] = gaps_of_t(t)
        chip.set_inputs(ins, {"q_main": (qm1 - qm) / dt, "q_cell": (qc1 - qc) / dt})
        assert chip.do_step(t, dt) == 0
        t += dt
        k += 1
    return chip.get_outputs()


def test_volume_conservation_long_run_with_ramps():
    chip = ChipNetwork("chip", air_volume_main=2e-9)
    def q(t):  # ramps up and down, cell pump pulses
        return (30 * UL_MIN * min(t / 20.0, 1.0) * (1.2 - 0.2 * math.cos(t)), 2 * UL_MIN * (int(t) % 7 == 0))
    def gaps(t):
        return 200e-6 * (0.6 + 0.4 * math.sin(0.3 * t)), (0.0 if 40 < t < 45 else 150e-6)
    dts = [1e-6, 1e-3, 0.05, 1.0, 0.31, 0.002]
    y = ramp_run(chip, 120.0, dts, q, gaps)
    pumped = y["volume_pumped"]
    # the integral of the linearly interpolated input, by hand: trapezoid per step equals
    # the exact integral of what was fed; compare the balance to round-off
    assert pumped > 0
    assert abs(pumped - y["volume_out"] - y["volume_stored"]) / pumped < 1e-12
    assert y["volume_stored"] > 0


def test_pumped_volume_matches_input_integral():
    chip = ChipNetwork("chip")
    q0, dq = 10 * UL_MIN, 1 * UL_MIN
    chip.set_inputs({"q_main": q0, "q_cell": 0.0}, {"q_main": dq})
    chip.do_step(0.0, 2.0)
    assert chip.get_output("volume_pumped") == pytest.approx(q0 * 2 + 0.5 * dq * 4, rel=1e-12)


def _valve_path(gap, hole_length=2e-3):
    """Valve inlet hole (0.5 mm) + land (eq. 4.10) + outlet hole (1 mm), Poiseuille holes."""
    holes = hy.poiseuille_tube_resistance(MU, hole_length, 0.25e-3) + hy.poiseuille_tube_resistance(MU, hole_length, 0.5e-3)
    return hy.rect_duct_resistance(MU, 2.5e-3, 500e-6, gap) + holes


def _equivalent_resistance(chip, gap):
    """Resistance from the chip inlet to atmosphere, by series/parallel reduction (q_cell = 0)."""
    R = chip.resistances
    Rv = _valve_path(gap)
    R_top = R["split"] + R["arm_above_junction"] + R["arm_below_junction"]
    R_bot = R["split"] + R["arm"]
    R_in = 1 / (1 / R_top + 1 / R_bot)
    R_out = (R["arm"] + Rv) / 2
    return R_in + R_out


def test_single_compliance_rc_time_constant():
    # only the main syringe node is compliant (the cell node is made ~1e-20 m^3/Pa, whose
    # mode is 1e-9 s and decoupled): tau = C * R_eq exactly, step response 1 - exp(-t/tau)
    C = 5e-13
    chip = ChipNetwork("chip", include_tubing=False, inlet_compliance=0.0,
                       syringe_compliance_main=C, syringe_compliance_cell=1e-20)
    R_eq = _equivalent_resistance(chip, 200e-6)
    tau = C * R_eq
    # the parasitic 1e-20 m^3/Pa adds C_cell/C = 2e-8 relative; hence rel=1e-7
    assert chip.time_constants()[0] == pytest.approx(tau, rel=1e-7)
    q = 20 * UL_MIN
    chip.set_inputs({"q_main": q})
    chip.do_step(0.0, tau)
    assert chip.get_output("p_inlet") == pytest.approx(q * R_eq * (1 - math.exp(-1)), rel=1e-7)
    chip.do_step(tau, 50 * tau)
    assert chip.get_output("p_inlet") == pytest.approx(q * R_eq, rel=1e-12)


def test_tubing_rc_time_constant():
    tube = Tubing("t", length=0.5)
    C, R = tube.C_wall, tube.R
    tau = C * R / 2  # one T-section: C between R/2 (flow source side) and R/2 (to p_out)
    assert tube.time_constants()[0] == pytest.approx(tau, rel=1e-12)
    q = 30 * UL_MIN
    tube.set_inputs({"q_in": q, "p_out": 0.0})
    tube.do_step(0.0, tau)
    assert tube.get_output("q_out") == pytest.approx(q * (1 - math.exp(-1)), rel=1e-10)
    # conservation
    y = tube.get_outputs()
    assert y["volume_in"] - y["volume_out"] == pytest.approx(y["volume_stored"], rel=1e-12)


def test_tubing_segments_converge_to_same_dc():
    for n in (1, 4):
        tube = Tubing("t", n_segments=n)
        tube.set_inputs({"q_in": 10 * UL_MIN, "p_out": 3.0})
        tube.do_step(0.0, 10.0)
        assert tube.get_output("p_in") == pytest.approx(3.0 + 10 * UL_MIN * tube.R, rel=1e-10)


def test_steady_state_pressures_by_hand():
    chip = ChipNetwork("chip")
    q = 30 * UL_MIN
    chip.set_inputs({"q_main": q})
    chip.do_step(0.0, 10.0)
    y = chip.get_outputs()
    R_eq = _equivalent_resistance(chip, 200e-6)
    assert y["p_inlet"] == pytest.approx(q * R_eq, rel=1e-10)
    assert y["p_pump_main"] == pytest.approx(q * (R_eq + chip.resistances["tube_main"]), rel=1e-10)
    assert y["p_valve_left"] == pytest.approx(q / 2 * _valve_path(200e-6), rel=1e-10)
    assert y["q_outlet_left"] == pytest.approx(q / 2, rel=1e-10)
    # strain rate from the outlet flow: e = alpha U / W, U = q_arm / W^2
    U = (q / 2) / chip.W ** 2
    assert y["strain_rate"] == pytest.approx(chip.alpha * U / chip.W, rel=1e-10)
    assert y["x_stagnation"] == pytest.approx(0.0, abs=1e-15)
    assert y["volume_out"] + y["volume_stored"] == pytest.approx(y["volume_pumped"], rel=1e-12)


def test_imbalance_signs():
    chip = ChipNetwork("chip")
    chip.set_inputs({"q_main": 30 * UL_MIN, "q_cell": 5 * UL_MIN, "gap_left": 100e-6, "gap_right": 200e-6})
    chip.do_step(0.0, 5.0)
    y = chip.get_outputs()
    assert y["q_outlet_right"] > y["q_outlet_left"]
    assert y["q_arm_top"] > y["q_arm_bottom"]
    eps_o = (y["q_outlet_right"] - y["q_outlet_left"]) / (y["q_outlet_right"] + y["q_outlet_left"])
    assert y["x_stagnation"] == pytest.approx(chip.dxs * chip.W * eps_o, rel=1e-12)
    assert np.sign(y["x_stagnation"]) == np.sign(chip.dxs)
    assert y["q_cell_channel"] == pytest.approx(5 * UL_MIN, rel=1e-9)
    # flow balance at the centre
    assert y["q_arm_top"] + y["q_arm_bottom"] == pytest.approx(y["q_outlet_left"] + y["q_outlet_right"], rel=1e-12)


@pytest.mark.parametrize("dt", [1e-6, 1e-3, 1.0])
def test_stable_at_any_step_and_at_leak_gap(dt):
    chip = ChipNetwork("chip")
    q = 30 * UL_MIN
    chip.set_inputs({"q_main": q, "gap_left": 0.0, "gap_right": -1e-6})
    n = 20 if dt < 1e-3 else 50
    for k in range(n):
        assert chip.do_step(k * dt, dt) == 0
    y = chip.get_outputs()
    assert all(math.isfinite(v) for v in y.values())
    assert y["R_valve_left"] == hy.valve_resistance(chip.p.leak_gap)
    # both valves leak-closed, the pressure climbs to ~1e4 Pa: the leak mode is ~1e9 times
    # slower than the tube modes; the pre-two-way network also drifted to 2e-11 here for a
    # leak gap 10 % off the default (round-off of that ratio over 50 steps), hence 1e-10
    assert abs(y["volume_pumped"] - y["volume_out"] - y["volume_stored"]) <= 1e-10 * y["volume_pumped"]
    if dt == 1.0:
        # closed outlets: the syringe pushes into the compliances, p ~ q t / sum(C)
        C_sum = float(np.sum(chip.C_all))
        assert y["p_pump_main"] == pytest.approx(q * 50.0 / C_sum, rel=0.02)


def test_large_step_equals_many_small_steps():
    a, b = ChipNetwork("a"), ChipNetwork("b")
    for c in (a, b):
        c.set_inputs({"q_main": 20 * UL_MIN, "q_cell": 1 * UL_MIN, "gap_right": 120e-6},
                     {"q_main": 1 * UL_MIN})
    a.do_step(0.0, 1.0)
    for k in range(1000):
        b.do_step(k * 1e-3, 1e-3)
    np.testing.assert_allclose(a.x, b.x, rtol=1e-9, atol=1e-20)


def test_continuous_form_matches_exact_step():
    chip = ChipNetwork("chip")
    u = np.array([25 * UL_MIN, 3 * UL_MIN, 150e-6, 80e-6, 0.3 * UL_MIN, -0.2 * UL_MIN])
    chip.set_input_vector(u)
    x0 = chip.x.copy()
    sol = solve_ivp(lambda t, x: chip.derivatives(t, x, u), (0, 0.2), x0, method="Radau",
                    rtol=1e-10, atol=1e-22)
    chip.do_step(0.0, 0.2)
    np.testing.assert_allclose(sol.y[:, -1], chip.x, rtol=1e-6, atol=1e-6 * np.abs(chip.x).max())


def test_uses_fem_coefficients_when_available():
    chip = ChipNetwork("chip", width=100e-6)
    try:
        from components.fluidics.crossslot_flow import load_coefficients
        c = load_coefficients(100e-6)
    except Exception:
        pytest.skip("components.fluidics.crossslot_flow not available")
    assert chip.alpha == c["alpha"]
    assert chip.coefficient_source == "components.fluidics.crossslot_flow"
    chip2 = ChipNetwork("chip", alpha=1.0)
    assert chip2.alpha == 1.0 and chip2.dxs == c["dxs_d_outlet_imbalance"]


@pytest.mark.parametrize("kind", ["lumped", "pressure_fed"])
def test_the_strain_output_integrates_the_strain_rate(kind):
    """d strain / dt = strain_rate at random states, flows or inlet pressures, gaps and swept
    flows (the outlet arms' flow is the outflow minus the swept flow: the nodes downstream of
    the centre are algebraic), and strain = 0 at rest."""
    from components.fluidics.chip import PressureFedChip
    chip = ChipNetwork("chip") if kind == "lumped" else PressureFedChip("chip")
    names = chip.output_names()
    n = chip.nc
    assert chip.outputs(0.0, np.zeros(n + 5), np.array([0.0, 0.0, 100e-6, 100e-6, 0.0, 0.0]))[names.index("strain")] == 0
    rng = np.random.default_rng(3)
    for _ in range(50):
        x = np.r_[rng.uniform(0, 50, n), rng.uniform(0, 1e-9, 5)]
        feed = rng.uniform(0, 2, 2) * (UL_MIN if kind == "lumped" else 30.0)
        u = np.r_[feed, rng.uniform(2e-6, 200e-6, 2), rng.normal(0, 0.3 * UL_MIN, 2)]
        dx = chip.derivatives(0.0, x, u)
        y = chip.outputs(0.0, x, u)
        rate = chip.strain_per_volume * (dx[n] + dx[n + 1] - dx[n + 3])
        assert rate == pytest.approx(y[names.index("strain_rate")], rel=1e-9, abs=1e-12)
        assert y[names.index("strain")] == pytest.approx(chip.strain_per_volume * (x[n] + x[n + 1] - x[n + 3]), rel=1e-14)


def test_the_strain_over_a_run_is_the_time_integral_of_the_strain_rate():
    """Exact steps with ramped flows and moving gaps: strain(t) against the trapezoid of the
    strain rate sampled at every 1e-4 s step (second-order in the step)."""
    chip = ChipNetwork("chip")
    dt, integral, e_prev = 1e-4, 0.0, 0.0
    for k in range(3000):
        t = k * dt
        ins = {"q_main": 2 * UL_MIN * (1 + 0.5 * math.sin(7 * t)), "q_cell": 0.2 * UL_MIN,
               "gap_left": 60e-6 * (1 + 0.3 * math.sin(20 * t)), "gap_right": 60e-6,
               "q_displaced_left": 0.05 * UL_MIN * math.cos(20 * t)}
        chip.set_inputs(ins)
        assert chip.do_step(t, dt) == 0
        e = chip.get_output("strain_rate")
        integral += 0.5 * (e_prev + e) * dt          # from rest: e = 0 at t = 0
        e_prev = e
    assert chip.get_output("strain") == pytest.approx(integral, rel=2e-4)   # 5e-5 off; a lost swept flow: 2e-2

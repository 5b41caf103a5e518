"""On-chip pneumatic (Quake-type) valve (issue 15, item 4b): clamped-strip deflection, the
volume it sweeps, a stable implicit coupling to the chamber, and its commissioned plant."""
import math

import numpy as np
import pytest

from components.valve.pneumatic_valve import PneumaticValve


def _static(v, command, p_ch=0.0):
    v.set_inputs({"command": command, "p_gauge": p_ch})
    v.do_step(v.t, 1e-3)
    return v.get_outputs()


def test_deflection_is_the_clamped_strip_mean():
    """w_m = (8/15) (p_c - p_ch) a^4 / (384 D), D = E t^3 / (12 (1 - nu^2)), by hand."""
    v = PneumaticValve("v", fidelity="quasi_static", ideal_dac=True)
    a, t, E, nu = 300e-6, 30e-6, 1731e3, 0.49
    D = E * t ** 3 / (12 * (1 - nu ** 2))
    y = _static(v, 2.0, p_ch=500.0)                       # 4 kPa control, 0.5 kPa below the membrane
    w = 8 / 15 * 3500.0 * a ** 4 / (384 * D)
    assert y["deflection"] == pytest.approx(w, rel=1e-12)
    assert y["gap"] == pytest.approx(30e-6 - w, rel=1e-12)
    assert _static(v, 10.0)["gap"] == pytest.approx(1e-6)  # 20 kPa closes it to the leak gap


def test_swept_volume_is_area_times_mean_deflection_change():
    v = PneumaticValve("v", ideal_dac=True)
    swept, dt = 0.0, 1e-3
    for k in range(200):
        v.set_inputs({"command": 3.0 + 2.0 * math.sin(0.05 * k), "p_gauge": 3.0, "R_chamber": 8e11})
        v.do_step(k * dt, dt)
        swept += v.get_output("q_displaced") * dt
    assert swept == pytest.approx(v.area * v.get_output("deflection"), rel=1e-12)


def test_implicit_chamber_coupling_relaxes_without_overshoot():
    """Closing against a chamber that is a pure resistance R (p_ch = R q_displaced): the
    deflection relaxes monotonically to the static value even at dt = 5 C_m R, where an
    explicit exchange would oscillate (its factor 1 - dt / (C_m R) = -4)."""
    v = PneumaticValve("v", ideal_dac=True, fidelity="quasi_static")
    C_m = v.area * v.c_w
    R = 1e-3 / (5 * C_m)
    w_static = _static(PneumaticValve("s", ideal_dac=True, fidelity="quasi_static"), 2.0)["deflection"]
    ws, q = [], 0.0
    for k in range(40):
        v.set_inputs({"command": 2.0, "p_gauge": R * q, "R_chamber": R})
        v.do_step(k * 1e-3, 1e-3)
        q = v.get_output("q_displaced")
        ws.append(v.get_output("deflection"))
    assert np.all(np.diff(ws) >= -1e-18) and ws[-1] == pytest.approx(w_static, rel=1e-6)


def test_commissioned_device_sits_at_the_design_gap():
    from cosim.scenario import read_scenario
    _, raw = read_scenario("scenarios/hold_and_ramp_pneumatic.yaml")
    c = raw["derived"]["commissioning"]
    assert float(c["gap_left"]) == pytest.approx(17.6e-6, rel=1e-9)
    assert float(c["x_stagnation_at_bias"]) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.slow
def test_low_frequency_sine_gain_is_the_commissioned_static_gain():
    """Time-domain sine at 0.1 Hz through the chip and both valves (swept flow included)
    against the commissioned static G (a central difference on the static device)."""
    from components.valve.alternatives import pneumatic_sine
    from cosim.scenario import read_scenario
    from cosim.units import parse_quantity
    _, raw = read_scenario("scenarios/hold_and_ramp_pneumatic.yaml")
    G = parse_quantity(raw["components"]["controller"]["parameters"]["plant_gain"], "m/V")
    amp = 5e-4
    assert pneumatic_sine(raw, 0.1, amp) / amp == pytest.approx(abs(G), rel=0.01)


def test_control_line_is_an_exact_first_order_low_pass():
    """A set-point step through a (near-instant) regulator and the line: p_c = P (1 - e^(-t/tau_line))."""
    tau, P = 20e-3, 4000.0
    v = PneumaticValve("v", ideal_dac=True, time_constant=1e-6, update_rate=1e5, line_time_constant=tau)
    dt, err = 1e-3, 0.0
    for k in range(100):
        v.set_inputs({"command": 2.0, "p_gauge": 0.0, "R_chamber": 0.0})
        v.do_step(k * dt, dt)
        err = max(err, abs(v.get_output("control_pressure") - P * (1 - math.exp(-(k + 1) * dt / tau))))
    assert err < 1e-3 * P                 # the regulator reaches P within its first 10 us update


@pytest.fixture(scope="module")
def fast_supply_device():
    """The commissioned pneumatic device with a near-instant regulator and no line filter."""
    from cosim.scenario import read_scenario
    over = [f"components.valve_{s}.parameters.{k}={v}" for s in ("left", "right")
            for k, v in (("time_constant", "10 us"), ("line_time_constant", "0 s"))]
    return read_scenario("scenarios/hold_and_ramp_pneumatic.yaml", over)[1]


@pytest.mark.slow
def test_swept_flow_zero_and_its_cancellation_by_the_matched_line(fast_supply_device):
    """Time domain, 0.5 uL/min: with no lag x_s per command is G_0 (1 + j w T_z), so |H(3 Hz)| /
    |H(0.1 Hz)| = sqrt(1 + (2 pi 3 T_z)^2) with T_z from the chip's static slopes
    (:func:`swept_flow_zero`, an independent calculation); a line low-pass tau_line = T_z
    cancels the zero: |H| flat to 3 % from 0.1 to 30 Hz."""
    import copy

    from components.control.commissioning import operating_flow, controller_parameters
    from components.valve.alternatives import pneumatic_sine
    from components.valve.pneumatic_valve import swept_flow_zero
    raw = fast_supply_device
    T_z = swept_flow_zero(raw, operating_flow(controller_parameters(raw)))
    assert 0.03 < T_z < 0.1
    amp = 1e-4
    h = {f: pneumatic_sine(raw, f, amp) for f in (0.1, 3.0)}
    assert h[3.0] / h[0.1] == pytest.approx(math.hypot(1.0, 2 * math.pi * 3.0 * T_z), rel=0.03)
    matched = copy.deepcopy(raw)
    for s in ("left", "right"):
        matched["components"][f"valve_{s}"]["parameters"]["line_time_constant"] = f"{T_z} s"
    h0 = pneumatic_sine(matched, 0.1, amp)
    for f in (3.0, 30.0):
        assert pneumatic_sine(matched, f, amp) / h0 == pytest.approx(1.0, abs=0.03)

"""SyringePump: exact step volumes, pulse-train frequency, profiles, errors, events."""
import math

import numpy as np
import pytest

from components.fluidics.chip import ChipNetwork
from components.fluidics.pumps import SyringePump
from cosim.component import DiscreteComponent
from cosim.system import Connection, System
from cosim.variables import output, parameter

UL_MIN = 1e-9 / 60


def run(pump, dts, t0=0.0):
    t, rec = t0, []
    for dt in dts:
        v0 = pump.get_output("volume")
        pump.do_step(t, dt)
        t += dt
        rec.append((t, dt, pump.get_output("q"), pump.get_output("volume"), v0))
    return np.array(rec)


def test_minimum_flow_eq_4_22():
    # Q_min = volume/stroke * v_min with v_min = 0.18 um/min (thesis 4.5)
    v_min = 0.18e-6 / 60
    for V, s, ref_ul_min in ((50e-9, 50.8e-3, 0.00018), (10e-6, 50e-3, 0.036)):
        pump = SyringePump("p", syringe_volume=V, stroke=s)
        assert pump.area * v_min / UL_MIN == pytest.approx(ref_ul_min, rel=0.02)


@pytest.mark.parametrize("fidelity", ["pulse", "mean"])
def test_volume_is_q_dt_every_step(fidelity):
    rng = np.random.default_rng(1)
    pump = SyringePump("p", fidelity=fidelity, reproducibility=0.0,
                       profile=[{"t": 0, "q": "5 uL/min"}, {"t": "3 s", "q": "40 uL/min", "ramp": True},
                                {"t": "5 s", "q": "1 uL/min"}])
    rec = run(pump, rng.uniform(1e-4, 0.3, 60))
    np.testing.assert_allclose(rec[:, 3] - rec[:, 4], rec[:, 2] * rec[:, 1], rtol=1e-12, atol=1e-22)


def test_ramp_volume_exact_at_any_macro_step():
    # mean fidelity: delivered volume = analytic integral of the profile
    prof = [{"t": "1 s", "q": "10 uL/min"}, {"t": "3 s", "q": "30 uL/min", "ramp": True}]
    def V(t):  # by hand: 0 before 1 s, 10 hold... ramp 10->30 between 1 and 3 s, then 30
        q1, q2 = 10 * UL_MIN, 30 * UL_MIN
        if t <= 1:
            return 0.0
        if t <= 3:
            s = t - 1
            return q1 * s + 0.5 * (q2 - q1) / 2 * s * s
        return (q1 + q2) + q2 * (t - 3)
    for dt in (1e-3, 0.37, 1.0):
        pump = SyringePump("p", fidelity="mean", reproducibility=0.0, profile=prof)
        n = int(round(5.0 / dt))
        rec = run(pump, [dt] * n)
        assert rec[-1, 3] == pytest.approx(V(rec[-1, 0]), rel=1e-12)
        pulse = SyringePump("p", fidelity="pulse", reproducibility=0.0, profile=prof)
        recp = run(pulse, [dt] * n)
        assert 0 <= V(recp[-1, 0]) - recp[-1, 3] < pulse.step_volume * (1 + 1e-9)


def test_pulse_train_frequency_at_low_rate():
    # 10 mL / 50 mm syringe at 0.2 uL/min: plunger speed v = Q stroke / V
    Q = 0.2 * UL_MIN
    # instantaneous micro-steps (f_n 1 MHz): each step lands inside one 10 ms macro step
    pump = SyringePump("p", reproducibility=0.0, profile=f"{0.2} uL/min", step_natural_frequency=1e6)
    v = Q * 50e-3 / 10e-6
    delta = 3.175e-6 / 16
    f_expected = v / delta
    dt = 0.01
    rec = run(pump, [dt] * 6000)  # 60 s, period ~ 0.3 s
    pulses = rec[rec[:, 2] > 0]
    # every pulse carries exactly one micro-step volume
    np.testing.assert_allclose(pulses[:, 2] * dt, pump.step_volume, rtol=1e-9)
    times = pulses[:, 0]
    f_measured = (len(times) - 1) / (times[-1] - times[0])
    assert f_measured == pytest.approx(f_expected, rel=0.01)
    assert pump.get_output("step_frequency") == pytest.approx(f_expected, rel=1e-12)
    # between pulses the flow is zero: a pulse train, not a constant flow
    assert np.mean(rec[:, 2] > 0) < 0.05


def test_follow_mode_integrates_extrapolated_input_exactly():
    pump = SyringePump("p", mode="follow", fidelity="mean", reproducibility=0.0)
    q0, dq, dt = 10 * UL_MIN, 2 * UL_MIN, 0.5
    pump.set_inputs({"q_command": q0}, {"q_command": dq})
    pump.do_step(0.0, dt)
    assert pump.get_output("volume") == pytest.approx(q0 * dt + 0.5 * dq * dt * dt, rel=1e-13)
    assert pump.get_output("q") == pytest.approx(q0 + 0.5 * dq * dt, rel=1e-13)


def test_accuracy_and_reproducibility():
    gains = np.array([SyringePump("p", seed=s).gain for s in range(400)])
    assert np.std(gains) == pytest.approx(0.0005, rel=0.15)
    assert abs(np.mean(gains) - 1) < 4 * 0.0005 / math.sqrt(400)
    assert SyringePump("p", seed=3).gain == SyringePump("p", seed=3).gain
    biased = SyringePump("p", accuracy_bias=0.0035, reproducibility=0.0, fidelity="mean", profile="10 uL/min")
    biased.do_step(0.0, 60.0)
    assert biased.get_output("volume") == pytest.approx(10e-9 * 1.0035, rel=1e-12)


PROFILE = [{"t": 0, "q": "1 uL/min"}, {"t": "2 s", "q": "3 uL/min", "ramp": True}, {"t": "5 s", "q": "0 uL/min"}]


def test_profile_breakpoints_are_events():
    pump = SyringePump("p", profile=PROFILE, fidelity="mean")
    assert pump.next_event_time(0.0) == pytest.approx(2.0)
    assert pump.next_event_time(2.0) == pytest.approx(5.0)
    assert pump.next_event_time(5.0) is None


@pytest.mark.parametrize("phase", [0.0, 0.5, 0.9])
def test_pulse_micro_step_instants_are_events_on_constant_and_ramped_segments(phase):
    """Each event is the instant the ideal volume reaches the next (k - phi) dV: checked against
    the profile's exact integral (the count advanced as the master's time_event does)."""
    pump = SyringePump("p", profile=PROFILE, syringe_volume=250e-9, stroke=60e-3, reproducibility=0.0,
                       step_phase=phase)
    t, instants = 0.0, []
    while (te := pump.next_event_time(t)) is not None:
        pump.x[0] = pump.profile.integral(te)
        pump.x = pump.time_event(te, pump.x, pump.u)
        instants.append(te)
        t = te
    steps = [te for te in instants if te not in (2.0, 5.0)]
    assert len(steps) == math.floor(pump.profile.integral(5.0) / pump.step_volume + phase + 1e-9)
    levels = np.array([pump.profile.integral(te) for te in steps]) / pump.step_volume
    np.testing.assert_allclose(levels, np.arange(1, len(steps) + 1) - phase, rtol=0, atol=1e-9)


def test_end_of_stroke_stalls():
    pump = SyringePump("p", fill_volume=1e-9, fidelity="mean", reproducibility=0.0, profile="60 uL/min")
    rec = run(pump, [0.01] * 200)  # 1 uL is gone after 1 s
    assert rec[-1, 3] == pytest.approx(1e-9)
    assert rec[-1, 2] == 0.0


def test_bad_profile_raises():
    from cosim.component import ParameterError
    with pytest.raises(ParameterError):
        SyringePump("p", profile=[{"t": "1 s", "q": "3"}])
    with pytest.raises(ParameterError):
        SyringePump("p", mode="bogus")


@pytest.mark.parametrize("phase", [0.0, 0.4])
def test_micro_step_rise_is_the_critically_damped_step_response(phase):
    """One micro-step at t1 = (1 - phi) dV / Q: V(t) = dV [1 - (1 + w s) exp(-w s)], s = t - t1."""
    f_n = 150.0
    w = 2 * math.pi * f_n
    probe = SyringePump("p", reproducibility=0.0)
    Q = probe.step_volume / 0.5                       # one step every 0.5 s
    pump = SyringePump("p", reproducibility=0.0, profile=f"{Q} m^3/s",
                       step_natural_frequency=f_n, step_phase=phase)
    t1 = 0.5 * (1 - phase)
    dt = 1.7e-4
    rec = run(pump, [dt] * int((t1 + 0.03) / dt))
    t, vol = rec[:, 0], rec[:, 3]
    s = np.clip(t - t1, 0.0, None)
    expected = np.where(t > t1, pump.step_volume * (1 - (1 + w * s) * np.exp(-w * s)), 0.0)
    np.testing.assert_allclose(vol, expected, rtol=0, atol=1e-9 * pump.step_volume)
    # a few ms: 10-90 % rise 3.36 / w
    t10, t90 = (t[np.argmax(vol >= f * pump.step_volume)] - t1 for f in (0.1, 0.9))
    assert t90 - t10 == pytest.approx(3.357 / w, abs=2 * dt)


def test_pulse_train_with_rise_conserves_volume_into_the_compliant_chip():
    """Pump (pulse, finite rise) -> chip with the syringe barrel + plunger seal compliance:
    the pump's volume is the chip's pumped volume, and pumped = out + stored (incl. C p at
    the pump node) to round-off."""
    from components.fluidics.chip import ChipNetwork

    pump = SyringePump("p", reproducibility=0.0, profile="20 uL/min")     # 8.4 micro-steps/s
    chip = ChipNetwork("chip", width=100e-6, gap_left_default=30e-6, gap_right_default=30e-6,
                       syringe_compliance_main=8e-14 + 2.45e-13)              # barrel + plunger seal
    t, dt = 0.0, 1e-3
    for _ in range(1500):
        pump.do_step(t, dt)
        chip.set_inputs({"q_main": pump.get_output("q")})
        chip.do_step(t, dt)
        t += dt
    y = chip.get_outputs()
    assert y["volume_pumped"] == pytest.approx(pump.get_output("volume"), rel=1e-12)
    assert y["volume_stored"] > 1e-3 * y["volume_pumped"]
    assert abs(y["volume_pumped"] - y["volume_out"] - y["volume_stored"]) <= 1e-12 * y["volume_pumped"]


class FlowSetpoint(DiscreteComponent):
    """Commands 2 and 3 uL/min in turn every 40 ms (a controller's set point, held)."""
    variables = (parameter("period", "s", 0.04, "sample period", min=1e-3, max=1.0),
                 output("q", "m^3/s", 0.0, "commanded flow"))

    @property
    def sample_period(self):
        return self.p.period

    def sample(self, t_k, u):
        self.y[0] = (2.0 if round(t_k / self.p.period) % 2 == 0 else 3.0) * UL_MIN


def _pump_into_chip(mode):
    pump = SyringePump("pump", syringe_volume=250e-9, stroke=60e-3, reproducibility=0.0, mode=mode,
                       profile="2 uL/min")                                      # 40 micro-steps/s
    chip = ChipNetwork("chip", width=100e-6, gap_left_default=30e-6, gap_right_default=30e-6,
                       syringe_compliance_main=8e-14 + 2.45e-13)              # barrel + plunger seal
    chip.set_inputs({"gap_left": 30e-6, "gap_right": 30e-6})    # (NaN = default: not in the CasADi form)
    comps, links = {"pump": pump, "chip": chip}, [Connection("pump.q", "chip.q_main")]
    if mode == "follow":
        comps["setpoint"] = FlowSetpoint("setpoint")
        links.append(Connection("setpoint.q", "pump.q_command"))
    return System(comps, links), pump, chip


def _exact_delivered(pump, t, q_of):
    """dV sum_k [1 - (1 + w s_k) exp(-w s_k)]: step instants from the exact ideal volume."""
    grid = np.linspace(0.0, t, 600001)
    ideal = np.concatenate([[0.0], np.cumsum(q_of(grid[:-1] + 0.5 * np.diff(grid)) * np.diff(grid))])
    n = int(math.floor(ideal[-1] / pump.step_volume + 1e-9))
    t_k = np.interp(pump.step_volume * np.arange(1, n + 1), ideal, grid)
    s = t - t_k
    w = pump.omega
    return pump.step_volume * np.sum(1 - (1 + w * s) * np.exp(-w * s))


@pytest.mark.parametrize("mode", ["profile", pytest.param("follow", marks=pytest.mark.slow)])
def test_pulse_pump_into_a_compliant_chip_hybrid_equals_gauss_seidel_small_step(mode):
    """The continuous pulse form (micro-steps as time events, the rise as two states) under the
    hybrid master against the exact do_step under Gauss-Seidel 0.1 ms: the delivered volume is
    the closed-form rise sum, the chip receives all of it, and the pump-node pressure agrees."""
    from cosim.masters import MASTERS

    q_of = (lambda t: np.full_like(t, 2.0 * UL_MIN)) if mode == "profile" else \
        (lambda t: np.where(np.floor(t / 0.04 + 1e-9) % 2 == 0, 2.0, 3.0) * UL_MIN)
    T, runs = 0.15, {}
    for master, kw in (("hybrid", {"tolerance": 1e-4}), ("gauss_seidel", {})):
        system, pump, chip = _pump_into_chip(mode)
        m = MASTERS[master](system, 5e-3 if master == "hybrid" else 2.5e-4, **kw)
        trace = []
        m.run(T, on_step=lambda t: trace.append((t, chip.get_output("p_pump_main"))))
        runs[master] = (np.array(trace), pump.get_output("volume"), chip.get_output("volume_pumped"))
    exact = _exact_delivered(pump, T, q_of)
    assert exact > 5 * pump.step_volume
    for master, (_trace, vol, pumped) in runs.items():
        assert vol == pytest.approx(exact, abs=1e-3 * pump.step_volume), master
        assert pumped == pytest.approx(vol, rel=1e-9), master
    (th, ph), (tg, pg) = runs["hybrid"][0].T, runs["gauss_seidel"][0].T
    assert np.max(np.abs(ph - np.interp(th, tg, pg))) < 1e-3 * np.max(np.abs(pg))


@pytest.mark.parametrize("mode", ["profile", "follow"])
def test_pulse_casadi_form_is_the_numpy_form(mode):
    pump = SyringePump("p", syringe_volume=250e-9, stroke=60e-3, mode=mode, fill_volume=1e-10,
                       profile=[{"t": 0, "q": "1 uL/min"}, {"t": "1 s", "q": "-2 uL/min", "ramp": True}])
    f = pump.casadi_form()
    rng = np.random.default_rng(3)
    for _ in range(50):
        t = rng.uniform(0, 2)
        x = np.array([rng.uniform(-1e-11, 1.2e-10), rng.integers(0, 100), rng.normal(0, 1e-11), rng.normal(0, 1e-10)])
        u = np.array([rng.normal(0, 2e-11)])
        dx, y = (np.asarray(v).ravel() for v in f(t, x, u))
        np.testing.assert_allclose(dx, pump.derivatives(t, x, u), rtol=1e-12, atol=0)
        np.testing.assert_allclose(y, pump.outputs(t, x, u), rtol=1e-12, atol=0)

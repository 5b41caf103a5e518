"""size-actuator: NLP feasibility, corrected appendix-H inputs, catalogue sensitivities, CLI."""
import argparse
import dataclasses
import json
import math

import numpy as np
import pytest
from scipy import signal

from components.valve import sizing as vs
from components.valve.membrane import Membrane
from components.valve.voice_coil import load_catalogue, load_drive


@pytest.fixture(scope="module")
def setup():
    spec = vs.Spec()
    mem = Membrane()
    cat = load_catalogue()
    return spec, mem.stiffness, mem.tip_area, load_drive(mode="voltage"), load_drive(mode="current"), vs.thermal_ref(cat), cat


def test_cycle_profile_is_the_triangular_velocity_profile(setup):
    spec = setup[0]
    x, acc = vs.cycle_profile(spec, n=4000)
    assert x.max() == pytest.approx(spec.stroke_cycle, rel=1e-3)
    assert np.abs(acc).max() == pytest.approx(4 * spec.stroke_cycle / (2 * spec.t_accel) ** 2)
    # D = v_max (t1 + t3) / 2 -> v_max = 0.04 m/s, a = 8 m/s^2 (thesis: 0.01, 2)
    assert spec.v_max == pytest.approx(0.04) and spec.a_max == pytest.approx(8.0)
    # double integration of the acceleration reproduces the position
    dt = 4 * spec.t_accel / len(x)
    v = np.cumsum(acc) * dt
    xi = np.cumsum(v) * dt
    assert np.max(np.abs(xi[: len(x) // 2] - x[: len(x) // 2])) < 0.01 * spec.stroke_cycle


def test_nlp_optimum_satisfies_every_constraint(setup):
    spec, k_mem, area, dv, di, ref, _ = setup
    ok, x = vs.solve_nlp(spec, k_mem, area, dv, ref)
    assert ok
    g, info = vs.evaluate_design(x, spec, k_mem, area, dv, ref)
    assert len(g) == 9
    for name, val in g.items():
        assert val <= 1e-6, name
    # independent checks of the active ones with the full model
    m = x["m_c"] + spec.payload_mass
    k = k_mem + x["k_s"]
    c = 2 * spec.damping_ratio * math.sqrt(k * m)
    L = spec.tau_e * x["R"]
    sys = signal.lti([x["G"] * x["Kf"]], np.polyadd(np.polymul([L, x["R"]], [m, c, k]), [x["Kf"] ** 2, 0]))
    w = np.logspace(0, 5, 20000)
    _, H = signal.freqresp(sys, w)
    mag = np.abs(H) / np.abs(H[0])
    f3 = w[np.argmax(mag < 1 / math.sqrt(2))] / (2 * math.pi)
    assert f3 >= 0.97 * spec.f_req                    # L neglected in the NLP: small effect
    dx_lsb = x["G"] * dv.lsb * x["Kf"] / (x["R"] * k)
    assert dx_lsb <= spec.dx_per_lsb_max * (1 + 1e-6)
    assert x["G"] * dv.v_max <= spec.v_amp_max * (1 + 1e-6)
    # RMS force: direct from the profile
    xs, acc = vs.cycle_profile(spec)
    F = m * acc + k * xs + spec.p_gauge_max * area
    assert np.sqrt(np.mean(F ** 2)) == pytest.approx(info["F_rms"], rel=1e-9)


def test_membrane_only_cannot_meet_the_bandwidth(setup):
    spec, k_mem, area, dv, di, ref, _ = setup
    # a 2nd-order x/V has -3 dB at most ~1.55 sqrt(k/m) (zeta -> 0); with the lightest coil
    m_min = 1e-3 + spec.payload_mass
    assert 1.56 * math.sqrt(k_mem / m_min) / (2 * math.pi) < spec.f_req
    spec2 = vs.Spec(spring_allowed=False)
    ok, x = vs.solve_nlp(spec2, k_mem, area, dv, ref)
    g, _ = vs.evaluate_design(x, spec2, k_mem, area, dv, ref)
    assert (not ok) or max(g.values()) > 1e-6


def test_catalogue_sensitivities_independent(setup):
    spec, k_mem, area, dv, di, ref, cat = setup
    for name, a in cat.items():
        d = vs.actuator_dynamics(a, k_mem, dv, di, spec.damping_ratio)
        assert d["voltage"]["dx_per_lsb"] == pytest.approx(dv.voltage_gain * dv.lsb * a.force_constant
                                                           / (a.resistance * k_mem), rel=1e-9)
        assert d["current"]["dx_per_lsb"] == pytest.approx(di.transconductance * dv.lsb * a.force_constant
                                                           / k_mem, rel=1e-9)
        # current drive: the mechanical resonance sqrt(k/m) survives (back-EMF rejected)
        assert d["current"]["resonance_hz"] == pytest.approx(math.sqrt(k_mem / a.moving_mass) / (2 * math.pi), rel=0.01)
        # voltage drive: back-EMF damping makes it overdamped, slowest tau ~ (c + Kf^2/R)/k
        tau = (a.force_constant ** 2 / a.resistance) / k_mem
        assert d["voltage"]["time_constants"][0] == pytest.approx(tau, rel=0.1)
        # both catalogue actuators are far too sensitive at the DAC's LSB
        g, _ = vs.evaluate_catalogue(a, spec, k_mem, area, dv, ref)
        assert g["resolution per LSB"] > 0


def test_appendix_h_corrected_loads(setup):
    spec, k_mem, area, dv, di, ref, cat = setup
    a = cat["A12-17-000A"]
    h = vs.appendix_h(a, spec, k_mem, area, 5.36, 10.0)
    assert h["thesis"]["F_peak"] == pytest.approx(11.265, rel=1e-3)        # eq. H.17 + H.15
    assert h["thesis"]["F_max"] == pytest.approx(34.78, rel=2e-3)          # eq. H.22
    # the corrected load is the membrane spring at the 200 um stroke plus the *gauge* pressure on
    # the 5 mm actuator tip (4.3.4): linear in the pressure with slope pi (2.5 mm)^2, whatever
    # the pressure drop the spec assumes
    loads = {p: vs.appendix_h(a, dataclasses.replace(spec, p_gauge_operating=p), k_mem, area, 5.36, 10.0)
             ["corrected"]["F_load_operating"] for p in (0.0, 50.0, 100.0)}
    assert loads[0.0] == pytest.approx(k_mem * 200e-6, rel=1e-9)
    assert (loads[100.0] - loads[0.0]) / 100.0 == pytest.approx(math.pi * 2.5e-3 ** 2, rel=1e-9)
    assert loads[50.0] == pytest.approx((loads[0.0] + loads[100.0]) / 2, rel=1e-12)
    co = h["corrected"]
    assert co["F_load_operating"] < 0.49 / 10      # 10x below the thesis's absolute-pressure 0.49 N
    assert co["overdesign"] > 10


def test_cli_writes_report(tmp_path, capsys):
    spec_file = tmp_path / "spec.yaml"
    spec_file.write_text("frame_rate: 15.0\np_gauge_max: 50.0\n")
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers()
    vs.register_cli(sub)
    args = ap.parse_args(["size-actuator", "--spec", str(spec_file), "--out", str(tmp_path / "o")])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "LA08-10-000A" in out and "A12-17-000A" in out and "NLP" in out
    assert (tmp_path / "o" / "report.txt").exists()
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["nlp_spring"]["converged"]
    assert all(v <= 1e-6 for v in summary["nlp_spring"]["constraints"].values())
    assert "15 fps" in out


@pytest.mark.slow
def test_dual_spec_x_s_per_lsb_is_the_dual_valves_step_response(setup):
    """The dual-valve spec's x_s per DAC step (one force step split over two chambers, on the
    10 Hz plateau of the two-valve plant) against a time-domain run of the commissioned
    hold_and_ramp_dual device (chip + DualValve exchanged at 0.1 ms): x_s 2 ms after a 1 mV
    step, per LSB, to 3 %; and the dual's centre needs no holding force."""
    from components.control.commissioning import controller_parameters, operating_flow
    from components.valve.plant_response import TWO_WAY_SIZED_VALVE as tw
    from components.device import lumped
    from cosim.scenario import given_parameters, read_scenario
    _, k_mem, area, dv, _, ref, cat = setup
    spec = dataclasses.replace(vs.Spec(), dual=True)
    plant = vs.two_way_plant(spec)
    coil = dataclasses.replace(cat["A12-17-000A"], force_constant=tw["force_constant"], resistance=tw["resistance"],
                               inductance=tw["inductance"], moving_mass=tw["moving_mass"])
    g, info = vs.evaluate_catalogue(coil, spec, k_mem, area, dv, ref, plant, G=tw["amplifier_gain"])
    assert info["F_hold"] == 0.0 and "holding force <= continuous" not in g

    _, raw = read_scenario("scenarios/hold_and_ramp_dual.yaml")
    q = operating_flow(controller_parameters(raw))
    ccls, cp = given_parameters(lumped(raw), "chip")      # the chip with its tubing, fed by flows
    chip = ccls("chip", **cp)
    vcls, vp = given_parameters(raw, "valve")
    assert vp["force_constant"] == tw["force_constant"] and vp["amplifier_gain"] == tw["amplifier_gain"]
    v = vcls("valve", **{**vp, "ideal_dac": True, "dac_update_rate": 0.0})
    chip.set_inputs(dict(q_main=q, q_cell=0.0, gap_left=v.get_output("gap_left"), gap_right=v.get_output("gap_right")))
    chip.do_step(0.0, 100.0)
    dt, step = 1e-4, 1e-3
    for k in range(20):
        co = chip.get_outputs()
        v.set_inputs(dict(command=step, p_gauge_left=co["p_chamber_left"], p_gauge_right=co["p_chamber_right"],
                          R_chamber_left=co["R_chamber_left"], R_chamber_right=co["R_chamber_right"]))
        v.do_step(v.t, dt)
        vo = v.get_outputs()
        chip.set_inputs(dict(q_main=q, q_cell=0.0, gap_left=vo["gap_left"], gap_right=vo["gap_right"],
                             q_displaced_left=vo["q_displaced_left"], q_displaced_right=vo["q_displaced_right"]))
        chip.do_step(chip.t, dt)
    per_lsb = abs(chip.get_output("x_stagnation")) / step * dv.lsb
    assert per_lsb == pytest.approx(info["dxs_lsb"], rel=0.03)

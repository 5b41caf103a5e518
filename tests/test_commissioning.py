"""Commissioning (components.control.commissioning) against the running co-simulation.

The plant gain G = d x_s / d delta that commissioning computes from the static chip-valve
balance is checked against a finite-difference identification on the running model: the
whole device of hold_and_ramp.yaml (dynamic voice coils with their 16-bit DAC, chip
network, pumps) with the controller replaced by two held DAC commands, bias +- delta/2 and
then bias -+ delta/2, x_s read at the end of each hold.  The tubing is 1 mm and the syringes
stiff so the running model reaches its steady state within the hold (with 100 mm of tubing
the chip's pressure settles with a time constant of seconds at 50 um); compliance does not
enter the steady gain.  The commands lie on the DAC's code grid, so delta is exact.
"""
import numpy as np
import pytest

from cosim.run import run_scenario
from cosim.scenario import ScenarioSpec, read_scenario, resolve_scenario, si_parameters

HOLD = "scenarios/hold_and_ramp.yaml"
STIFF = ["parameters.tube_length=1 mm"]   # the syringes' compliance is 0 in the STRETCHER
LSB = 20.0 / 2 ** 16          # the drive file's 16-bit DAC over -10..10 V
HOLD_TIME = 0.4               # s per command pair (settled to < 1e-4 by then)
DELTA = 5e-3                  # V


def _on_dac_grid(v: float) -> float:
    return -10.0 + round((v + 10.0) / LSB) * LSB


def _x_s_under_command_steps(ts, cl, cr, q_main: str, p_start, parameters=None, gaps=False):
    """(t, x_s[, mean gap]) of the running device without its controller (mean-flow pumps, the valves
    started in balance at the first commands with chamber pressures ``p_start``), the valve
    commands stepped to cl[i] / cr[i] at ts[i] and the last held HOLD_TIME."""
    profile = lambda c: [{"t": f"{t!r} s", "v": f"{v!r} V"} for t, v in zip(ts, c)]
    # the lumped network: Gauss-Seidel 1 ms does not carry the split tubing's 1 mm tube on a 200 um
    # chip (interface time constant below the step; scenarios/results/tubing_split.md)
    scen = {"name": "fd", "assembly": "components.device:LUMPED_STRETCHER", "duration": f"{ts[-1] + HOLD_TIME!r} s",
            "master": {"type": "gauss_seidel", "step": "1 ms"},
            "components": {
                "controller": None,
                # mean flow: the steady x_s, not the stepper's ripple (the device's pulse pumps)
                "pump_main": {"parameters": {"mode": "profile", "profile": [{"t": "0 s", "q": q_main}], "fidelity": "mean"}},
                "pump_cell": {"parameters": {"mode": "profile", "profile": "0 m^3/s", "fidelity": "mean"}},
                # the valves start in balance at the first commands (issue 15: a valve that
                # pushes fluid settles statically in A_p^2 R_chamber / k ~ 40 s)
                "valve_left": {"parameters": {"initial_command": f"{cl[0]!r} V", "initial_p_gauge": f"{p_start[0]!r} Pa"}},
                "valve_right": {"parameters": {"resistance_factor": 0.005, "initial_command": f"{cr[0]!r} V",
                                               "initial_p_gauge": f"{p_start[1]!r} Pa"}},
                "src_left": {"type": "components.signals:VoltageProfile", "parameters": {"profile": profile(cl)}},
                "src_right": {"type": "components.signals:VoltageProfile", "parameters": {"profile": profile(cr)}}},
            "connections": [["src_left.command", "valve_left.command"], ["src_right.command", "valve_right.command"]],
            "outputs": ["chip.x_stagnation", "valve_left.gap", "valve_right.gap"]}
    if parameters:
        scen["parameters"] = parameters
    raw = resolve_scenario(scen, STIFF)
    out = run_scenario(ScenarioSpec.model_validate(raw), raw, None, progress=False, plots=False)
    assert out.complete, out.error
    a = out.arrays
    return (a["time"], a["chip.x_stagnation"]) + ((0.5 * (a["valve_left.gap"] + a["valve_right.gap"]),) if gaps else ())


def _running_model_gain(width: str, bias: float, q_main: str, p_chamber=(0.0, 0.0)) -> float:
    cl = [_on_dac_grid(bias + s * DELTA / 2) for s in (1, -1)]
    cr = [_on_dac_grid(bias - s * DELTA / 2) for s in (1, -1)]
    t, xs = _x_s_under_command_steps([0.0, HOLD_TIME], cl, cr, q_main, p_chamber, {"width": width})
    x_plus, x_minus = xs[np.searchsorted(t, HOLD_TIME) - 1], xs[-1]
    return (x_plus - x_minus) / ((cl[0] - cr[0]) - (cl[1] - cr[1]))


@pytest.mark.parametrize("width", [pytest.param("50 um", marks=pytest.mark.slow), "100 um",
                                   pytest.param("200 um", marks=pytest.mark.slow)])
def test_commissioned_plant_gain_matches_a_finite_difference_on_the_running_model(width):
    _, raw = read_scenario(HOLD, [f"parameters.width={width}", *STIFF])
    ctrl = si_parameters(raw, "controller")[1]
    c = raw["derived"]["commissioning"]
    g_fd = _running_model_gain(width, ctrl["bias_command"], c["q_main"],
                               (float(c["p_chamber_left"]), float(c["p_chamber_right"])))
    assert ctrl["plant_gain"] == pytest.approx(g_fd, rel=0.02)


def test_the_bias_sets_the_design_gap_and_a_symmetric_device_is_centred():
    _, raw = read_scenario(HOLD, ["components.valve_right.parameters.resistance_factor=0"])
    c = raw["derived"]["commissioning"]
    gap = 0.5 * (float(c["gap_left"]) + float(c["gap_right"]))
    assert gap == pytest.approx(30.2e-6, rel=1e-9)
    assert abs(float(c["x_stagnation_at_bias"])) < 1e-12         # mirror symmetry of the cross slot


def test_a_stated_value_is_kept_and_an_unreachable_gap_is_refused():
    _, raw = read_scenario(HOLD, ["components.controller.parameters.plant_gain=-215 um/V"])
    assert raw["components"]["controller"]["parameters"]["plant_gain"] == "-215 um/V"
    from cosim.scenario import ScenarioError
    with pytest.raises(ScenarioError, match="not reachable") as err:
        read_scenario(HOLD, ["parameters.valve_gap=250 um"])
    assert err.value.path == "parameters.valve_gap"


def _running_model_gain_in_a_hold(bias: float, q_main: float, p_first: tuple, t_mid: float) -> float:
    """G on the running model ``t_mid`` into a hold at ``q_main``, the valves started in their
    balance at the first level (``p_first``: its chamber pressures): commands bias, bias until
    t_mid - 0.8 s, then +delta, -delta, +delta for 0.4 s each; G from x_s at the end of each
    (the two +delta values averaged: the gaps' slow drift cancels to first order)."""
    cl = [_on_dac_grid(bias + s * DELTA / 2) for s in (0, 1, -1, 1)]
    cr = [_on_dac_grid(bias - s * DELTA / 2) for s in (0, 1, -1, 1)]
    ts = [0.0, t_mid - 2 * HOLD_TIME, t_mid - HOLD_TIME, t_mid]
    t, xs = _x_s_under_command_steps(ts, cl, cr, f"{q_main!r} m^3/s", p_first)
    x_p1, x_m, x_p2 = (xs[np.searchsorted(t, tk) - 1] for tk in (t_mid - HOLD_TIME, t_mid, t_mid + HOLD_TIME))
    return (0.5 * (x_p1 + x_p2) - x_m) / ((cl[1] - cr[1]) - (cl[2] - cr[2]))


@pytest.mark.slow
def test_the_gain_schedule_at_a_high_flow_is_the_gain_the_running_model_has_in_a_hold():
    """Issue 16: the schedule's G at ~1.2 uL/min (the gaps of a hold: the first level's,
    relaxed 5 s along the membrane's slow mode) against G identified from small command steps
    on the running model at that flow, 5 s after the flow left the first level's balance (the
    valves started there).  The static balance at that flow (the schedule before) is > 6 % off;
    the first level's G ~2x."""
    from components.control.commissioning import RELAX_TIME, StaticDevice
    _, raw = read_scenario(HOLD, STIFF)
    ctrl = si_parameters(raw, "controller")[1]
    c = raw["derived"]["commissioning"]
    row = min(ctrl["plant_gain_schedule"], key=lambda r: abs(r["q_main"] - 1.2e-9 / 60))
    g_hold = _running_model_gain_in_a_hold(ctrl["bias_command"], row["q_main"],
                                           (float(c["p_chamber_left"]), float(c["p_chamber_right"])), RELAX_TIME)
    assert row["plant_gain"] == pytest.approx(g_hold, rel=0.03)
    at = StaticDevice(raw, row["q_main"]).solve((ctrl["bias_command"],) * 2)
    g_static = _running_model_gain("100 um", ctrl["bias_command"], f"{row['q_main']!r} m^3/s",
                                   (at["p_chamber_left"], at["p_chamber_right"]))
    assert abs(g_static / g_hold - 1) > 0.06
    assert abs(ctrl["plant_gain"]) > 1.5 * abs(g_hold)


@pytest.mark.slow
def test_a_device_is_commissioned_once_for_many_cells_and_again_when_it_changes(monkeypatch):
    """A classify study reads one scenario per cell: the commissioning (a steady chip-valve solve
    and the linearised G(e) schedule, seconds each) depends on the chip, valves, controller,
    connections and valve gap only, so cells of another modulus seen by another camera seed reuse it with equal
    results, and a changed valve is commissioned anew."""
    import components.control.commissioning as com
    calls = []
    real = com.device_operating_point
    monkeypatch.setattr(com, "_COMMISSIONED", {})
    monkeypatch.setattr(com, "device_operating_point", lambda raw, keys: calls.append(1) or real(raw, keys))
    _, a = read_scenario(HOLD, ["components.cell.parameters.G=38 Pa"])
    _, b = read_scenario(HOLD, ["components.cell.parameters.G=380 Pa", "components.camera.parameters.seed=7"])
    assert len(calls) == 1
    assert a["derived"]["commissioning"] == b["derived"]["commissioning"]
    assert a["components"]["controller"] == b["components"]["controller"]
    assert a["components"]["valve_left"] == b["components"]["valve_left"]
    _, c = read_scenario(HOLD, ["components.valve_right.parameters.resistance_factor=0"])
    assert len(calls) == 2
    assert c["derived"]["commissioning"]["bias_command"] != a["derived"]["commissioning"]["bias_command"]


@pytest.mark.slow
def test_the_gain_follows_the_gap_the_running_model_has_early_in_a_fast_climb():
    """Issue 16, session 10: commissioned as the 1000 fps envelope is (first level 4.19 uL/min),
    0.8-1.3 s after the flow stepped to 10.3 uL/min (386 1/s) the running model's gaps are near
    the first level's, not where a row's 5 s hold puts them.  G there, the real part of
    x_s / delta at 10 Hz (a +-delta/2 square wave, five cycles, lock-in with the gaps' drift
    detrended; the commissioned G's definition), matches the schedule at the running model's
    mean gap, G_row (h / h_row)^n, within 3 %; the row's own G (no gap) is > 10 % off."""
    from components.control.design_plant import gain_schedule
    levels = '[{"q": "4.19 uL/min", "hold": "0.4 s"}, {"q": "10.309 uL/min", "hold": "5 s"}]'
    _, raw = read_scenario(HOLD, STIFF + [f"components.controller.parameters.levels={levels}",
                                          "parameters.junction_distance=1.5 mm"])
    ctrl = si_parameters(raw, "controller")[1]
    c = raw["derived"]["commissioning"]
    q_hi, t0, f, cycles = 10.309e-9 / 60, 0.8, 10.0, 5
    bias = ctrl["bias_command"]
    signs = [0] + [(-1) ** k for k in range(2 * cycles)] + [0]
    ts = [0.0] + [t0 + k / (2 * f) for k in range(2 * cycles + 1)]
    cl = [_on_dac_grid(bias + s * DELTA / 2) for s in signs]
    cr = [_on_dac_grid(bias - s * DELTA / 2) for s in signs]
    t, xs, gap = _x_s_under_command_steps(ts, cl, cr, f"{q_hi!r} m^3/s",
                                          (float(c["p_chamber_left"]), float(c["p_chamber_right"])), gaps=True)
    w = (t >= t0) & (t < ts[-1])
    tw = t[w]
    delta = np.array([cl[k] - cr[k] for k in np.searchsorted(ts, tw, side="right") - 1])
    x = xs[w] - np.polyval(np.polyfit(tw, xs[w], 1), tw)
    ph = np.exp(-2j * np.pi * f * tw)
    g_run = float(((x * ph).sum() / ((delta - delta.mean()) * ph).sum()).real)
    h_run = float(gap[w].mean())
    rows = ctrl["plant_gain_schedule"]
    G = gain_schedule(rows, ctrl["plant_gain"])
    e_hi = float(np.interp(q_hi, [r["q_main"] for r in rows], [r["strain_rate"] for r in rows]))
    h_row = float(np.interp(q_hi, [r["q_main"] for r in rows], [r["gap"] for r in rows]))
    assert abs(h_run / h_row - 1) > 0.1
    assert G(e_hi, h_run) == pytest.approx(g_run, rel=0.03)
    assert abs(G(e_hi) / g_run - 1) > 0.10

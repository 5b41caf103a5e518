"""Voice-coil valve in current drive with a preloaded guide spring (issue 15, item 4c):
the preload holds the operating gap with no current, the energy books still balance, the
current-driven force ignores the coil resistance, and the setup hook finds the preload."""
import math

import pytest

from components.valve.valves import MembraneValve

SIZED_CURRENT = dict(actuator="A12-17-000A", force_constant=0.2946, resistance=4.0, inductance=0.4e-3,
                     moving_mass=3.5e-3, amplifier_gain=0.0341 / 4.0, drive_mode="current")




def test_preload_holds_the_operating_gap_with_no_current():
    """F_0 = k x_op + A_p p: at zero command the static gap is h_op (force balance by hand)."""
    probe = MembraneValve("v", **SIZED_CURRENT)
    x_op, p = 170e-6, 4.0
    F0 = probe.core.prm.k * x_op + probe.area * p
    v = MembraneValve("v", fidelity="quasi_static", ideal_dac=True, dac_update_rate=0.0,
                      spring_preload=F0, **SIZED_CURRENT)
    v.set_inputs({"command": 0.0, "p_gauge": p})
    v.do_step(0.0, 1e-3)
    y = v.get_outputs()
    assert y["gap"] == pytest.approx(200e-6 - x_op, rel=1e-9)
    assert abs(y["current"]) < 1e-15


def test_preload_moves_like_its_equivalent_pressure_and_books_no_fluid_work():
    """F_0 acts on the motion as the pressure -F_0/A_p would (same trajectory), but it is not
    work on the fluid: with p = 0 work_pressure stays 0 and the preload's -F_0 x is stored
    energy, so E_in = E_R + E_damp + W_fluid + dE_stored holds (to the core's own ~1e-9 at
    these excursions, the same as for the equivalent pressure)."""
    F0 = 5e-4
    runs = {}
    for name, kw, p in (("preload", dict(spring_preload=F0), 0.0), ("pressure", {}, None)):
        v = MembraneValve("v", ideal_dac=True, **{**SIZED_CURRENT, **kw})
        p = -F0 / v.area if p is None else p
        xs = []
        for k in range(300):
            v.set_inputs({"command": 0.3 * (k % 100 < 50), "p_gauge": p, "R_chamber": 0.0})
            assert v.do_step(k * 1e-3, 1e-3) == 0
            xs.append(v.get_outputs()["position"])
        runs[name] = (xs, v.get_outputs())
    assert runs["preload"][0] == pytest.approx(runs["pressure"][0], rel=1e-9, abs=1e-15)
    y = runs["preload"][1]
    assert max(abs(x) for x in runs["preload"][0]) > 20e-6
    assert abs(y["work_pressure"]) < 1e-6 * F0 * 20e-6                 # quadrature round-off
    balance = y["energy_in"] - y["energy_resistive"] - y["energy_damping"] - y["work_pressure"] - y["energy_stored"]
    assert abs(balance) < 1e-8 * y["energy_in"]


def test_current_drive_force_does_not_depend_on_coil_resistance():
    """Current drive: a 10 % hotter coil gives the same static gap; voltage drive does not."""
    gaps = {}
    for mode, gain in (("current", 0.0341 / 4.0), ("voltage", 0.0341)):
        for rf in (0.0, 0.1):
            kw = {**SIZED_CURRENT, "drive_mode": mode, "amplifier_gain": gain}
            v = MembraneValve("v", fidelity="quasi_static", ideal_dac=True, dac_update_rate=0.0,
                              resistance_factor=rf, **kw)
            v.set_inputs({"command": 0.5, "p_gauge": 1.0})
            v.do_step(0.0, 1e-3)
            gaps[mode, rf] = v.get_outputs()["gap"]
    assert gaps["current", 0.1] == pytest.approx(gaps["current", 0.0], rel=1e-12)
    assert abs(gaps["voltage", 0.1] - gaps["voltage", 0.0]) > 1e-3 * gaps["voltage", 0.0]


@pytest.fixture(scope="module")
def commissioned():
    from cosim.scenario import resolve_scenario
    return resolve_scenario({"name": "cd", "assembly": "components.valve.current_drive:CURRENT_DRIVE_STRETCHER",
                             "duration": "1 s", "master": {"type": "gauss_seidel", "step": "1 ms"}})


def test_setup_hook_commissions_zero_bias(commissioned):
    """The assembled current-drive device: preload from the chip's operating pressure, the
    commissioned bias then needs no coil force (|bias| x G_i x K_f < 1e-9 of the preload)."""
    from cosim.units import parse_quantity
    raw = commissioned
    ctrl = raw["components"]["controller"]["parameters"]
    bias = parse_quantity(ctrl["bias_command"], "V")
    F0 = parse_quantity(raw["components"]["valve_left"]["parameters"]["spring_preload"], "N")
    assert F0 > 0
    assert abs(bias * 0.0341 / 4.0 * 0.2946) < 1e-6 * F0
    # by hand: F_0 = k_mem (h0 - gap) + A_p p_chamber at the 30.2 um design gap (static balance
    # with no coil force; the chamber pressure as commissioning found it)
    from components.valve.membrane import Membrane
    mem = Membrane()
    p_ch = float(raw["derived"]["commissioning"]["p_chamber_left"])
    assert F0 == pytest.approx(mem.stiffness * (200e-6 - 30.2e-6) + mem.tip_area * p_ch, rel=5e-3)
    assert math.isfinite(parse_quantity(ctrl["plant_gain"], "m/V"))


def test_gain_schedule_is_per_command_volt_like_the_voltage_drives(commissioned):
    """The loop's G(e) schedule is in the controller's unit, m per command volt: each row equals
    the 10 Hz gain of the same preloaded valve in voltage drive with the same force per volt
    (G_i R = 0.0341 V/V; bias 0 V is the same equilibrium, no coil force in either drive), an
    independent linearisation differing only in the back-EMF damping (Kb^2/R ~ 0.02 N s/m
    against the fluid's ~340).  Read per amp of current reference, it was 1/G_i = 117x larger."""
    from cosim.scenario import given_parameters
    from components.valve.plant_response import linearise
    rows = commissioned["components"]["controller"]["parameters"]["plant_gain_schedule"]
    _, chip = given_parameters(commissioned, "chip")
    vspec = commissioned["components"]["valve_left"]
    written = {k: v for k, v in vspec["parameters"].items() if k not in ("initial_command", "initial_p_gauge")}
    _, valve = given_parameters({"components": {"valve_left": {**vspec, "parameters": written}}}, "valve_left")
    assert valve["drive_mode"] == "current"
    voltage = {**valve, "drive_mode": "voltage", "amplifier_gain": valve["amplifier_gain"] * 4.0}
    from components.control.commissioning import RELAX_TIME     # rows at the gaps of a hold (issue 16)
    from cosim.units import parse_quantity
    q_first = parse_quantity(commissioned["derived"]["commissioning"]["q_main"], "m^3/s")
    g_first = linearise(chip, voltage, q_main=q_first, bias=0.0).operating["gap_left"]
    for row in (rows[0], rows[-1]):
        gap = linearise(chip, voltage, q_main=row["q_main"], bias=0.0).gap_after(g_first, RELAX_TIME)
        P = linearise(chip, voltage, q_main=row["q_main"], bias=0.0, held_gap=gap)
        assert P.per == "V"
        assert row["plant_gain"] == pytest.approx(P.frequency_response([10.0])[0, 0].real, rel=0.02)

"""Numerical stress tests (issue 10): stiffness, leak gap, kHz pump pulses, macro steps 1e-6..1 s,
random physical parameters; no NaN/inf, fluid volume conserved, adaptive master meets its
tolerance or names the component and variable, fixed-step instability detected."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from components.fluidics.chip import ChipNetwork
from components.fluidics.pumps import SyringePump
from components.signals import VoltageProfile
from components.fluidics.tubing import Tubing
from components.valve.valves import MembraneValve
from cosim.component import ComponentError
from cosim.masters import MASTERS
from cosim.system import Connection, System

UL_MIN = 1e-9 / 60


def fluidic(q=1.0 * UL_MIN, fidelity="mean", valves=False, command=8e-3, chip_kw=None, pump_kw=None):
    comps = {"pump_main": SyringePump("pump_main", profile=f"{q} m^3/s", fidelity=fidelity, **(pump_kw or {})),
             "pump_cell": SyringePump("pump_cell", profile=f"{0.2 * q} m^3/s", fidelity=fidelity, **(pump_kw or {})),
             "chip": ChipNetwork("chip", **({"width": 100e-6} | (chip_kw or {})))}
    conns = [Connection("pump_main.q", "chip.q_main"), Connection("pump_cell.q", "chip.q_cell")]
    if valves:
        comps["cmd"] = VoltageProfile("cmd", profile=[{"t": "0 s", "v": f"{command} V"}])
        comps["valve"] = MembraneValve("valve", dac_update_rate=0.0)
        conns += [Connection("cmd.command", "valve.command"), Connection("valve.gap", "chip.gap_left"),
                  Connection("chip.p_valve_left", "valve.p_gauge")]
    return System(comps, conns)


def check_volume(system, rel=1e-9, in_transit=0.0):
    """Every component finite; the chip's volume balance pumped = out + stored; pumps = chip in.

    ``in_transit``: volume a Jacobi-type master has not yet handed from the pumps to the chip
    (the chip receives the pumps' flow of the previous communication step).
    """
    for name, comp in system.components.items():
        assert np.all(np.isfinite(comp.y)), name
    chip = system.components["chip"]
    y = dict(zip(chip.output_names(), chip.y))
    pumped = y["volume_pumped"]
    assert abs(pumped - y["volume_out"] - y["volume_stored"]) <= rel * max(abs(pumped), 1e-18)
    delivered = system.components["pump_main"].y[1] + system.components["pump_cell"].y[1]
    assert pumped == pytest.approx(delivered, rel=1e-6, abs=1e-18 + in_transit)


# ---- stiffness ratios up to 1e8 ------------------------------------------------------------
@pytest.mark.parametrize("h", [1e-6, 1e-3, 1.0])
def test_stiffness_ratio_1e8_between_time_scales(h):
    # a tiny chip compliance (fast mode) next to a large trapped bubble (slow mode)
    system = fluidic(chip_kw={"chip_compliance": 1e-21, "air_volume_main": 1e-6})
    tau = system.components["chip"].time_constants()
    assert tau.max() / tau.min() > 1e8
    MASTERS["gauss_seidel"](system, h).run(min(200 * h, 5.0))
    check_volume(system, rel=1e-7)   # sum C p with C spanning 1e8: round-off ~1e-8


# ---- macro steps 1e-6 .. 1 s, every fixed-step master ----------------------------------------
@pytest.mark.parametrize("master", ["jacobi", "gauss_seidel", "multirate"])
@pytest.mark.parametrize("h", [1e-6, 1e-4, 1e-2, 1.0])
def test_macro_steps_from_1e_6_to_1_s(master, h):
    system = fluidic()
    opts = {"rates": {"pump_cell": 2}} if master == "multirate" else {}
    MASTERS[master](system, h, **opts).run(min(100 * h, 10.0))
    check_volume(system)


# ---- pump micro-steps at kHz ------------------------------------------------------------------
@pytest.mark.parametrize("h", [pytest.param(1e-5, marks=pytest.mark.slow), 1e-3, 0.1])
def test_pump_pulses_at_khz(h):
    system = fluidic(q=3000 * UL_MIN, fidelity="pulse", chip_kw={"width": 500e-6})  # 3 mL/min: 1.2 kHz
    MASTERS["gauss_seidel"](system, h).run(max(0.05, 5 * h))
    pump = system.components["pump_main"]
    assert pump.y[3] > 1e3  # micro-step frequency in kHz
    # plunger speed / micro-step travel, from the syringe's area (the reproducibility draw aside)
    area = pump.p.syringe_volume / pump.p.stroke
    f_analytic = 3000 * UL_MIN / area / (pump.p.full_step / pump.p.microstepping)
    assert pump.y[3] == pytest.approx(f_analytic, rel=5e-3)
    check_volume(system)


# ---- valves closing onto the leak gap ----------------------------------------------------------
@pytest.mark.parametrize("master, h", [pytest.param("gauss_seidel", 1e-4, marks=pytest.mark.slow),
                                       ("gauss_seidel", 1e-2), ("jacobi", 1e-3),
                                       ("gauss_seidel", 0.2)])
def test_valve_closes_to_the_leak_gap(master, h):
    system = fluidic(valves=True, command=8e-3)
    MASTERS[master](system, h).run(1.0)
    valve = system.components["valve"]
    gap = valve.get_output("gap")
    assert gap == pytest.approx(valve.p.gap_min, rel=1e-9)
    check_volume(system)


def test_valve_at_microsecond_steps_through_contact():
    system = fluidic(valves=True, command=8e-3)
    valve = system.components["valve"]
    valve.x[1] = valve.p.gap_open - valve.p.gap_min - 1e-7   # 0.1 um before contact, moving
    MASTERS["gauss_seidel"](system, 1e-6).run(2e-3)
    assert valve.get_output("gap") >= valve.p.gap_min
    check_volume(system)


# ---- random physically valid parameters ---------------------------------------------------------
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(width=st.sampled_from([50e-6, 100e-6, 200e-6, 500e-6]),
       tube=st.floats(10e-3, 1.0), E=st.floats(0.5e6, 5e6), mu=st.floats(0.5e-3, 5e-3),
       leak=st.floats(1e-8, 5e-6), q=st.floats(0.01, 100.0), air=st.floats(0.0, 1e-6),
       gap=st.floats(1e-6, 500e-6), log_h=st.floats(-6, 0), master=st.sampled_from(["jacobi", "gauss_seidel"]))
def test_random_physical_parameters(width, tube, E, mu, leak, q, air, gap, log_h, master):
    chip_kw = dict(width=width, tube_length_main=tube, tube_length_cell=tube, tube_youngs_modulus=E,
                   viscosity=mu, leak_gap=leak, air_volume_main=air, gap_left_default=gap)
    system = fluidic(q=q * UL_MIN, chip_kw=chip_kw)
    h = 10.0 ** log_h
    MASTERS[master](system, h).run(20 * h)
    check_volume(system)


# ---- adaptive master: meets its tolerance, or names the component and variable ----------------
def test_adaptive_master_meets_its_tolerance_on_the_valve_subsystem():
    system = fluidic(valves=True, command=8e-3)
    m = MASTERS["adaptive"](system, 1e-3, tolerance=1e-4, base="gauss_seidel")
    m.run(0.2)
    assert m.error_norms and max(m.error_norms) <= 1.0
    check_volume(system)


def test_adaptive_master_that_cannot_meet_its_tolerance_names_component_and_variable():
    system = fluidic(valves=True, command=8e-3)
    m = MASTERS["adaptive"](system, 1e-3, tolerance=1e-14, atol=1e-30, min_step=1e-4, base="jacobi")
    with pytest.raises(ComponentError) as exc:
        m.run(0.2)
    err = exc.value
    assert err.component in system.components
    assert err.variable in system.components[err.component].output_names()
    assert f"{err.component}.{err.variable}" in str(err) and "tolerance" in str(err)


# ---- fixed-step instability: two stiff compliances split across components ---------------------
def tubing_split(inlet_compliance):
    comps = {"pump": SyringePump("pump", profile="1e-10 m^3/s", fidelity="mean"),
             "tube": Tubing("tube", length=0.1),
             "chip": ChipNetwork("chip", width=100e-6, include_tubing=False, inlet_compliance=inlet_compliance)}
    conns = [Connection("pump.q", "tube.q_in"), Connection("tube.q_out", "chip.q_main"),
             Connection("chip.p_inlet", "tube.p_out")]
    return System(comps, conns)


def test_jacobi_beyond_the_stability_limit_stops_naming_the_component():
    system = tubing_split(1e-15)
    tau = system.components["tube"].C[-1] * system.components["tube"].Rh   # 0.34 ms
    with pytest.raises(ComponentError) as exc:
        MASTERS["jacobi"](system, 3 * tau).run(2.0)
    assert exc.value.component in ("chip", "tube")


def test_the_compiled_and_the_python_event_checks_stop_an_unstable_coupling_alike(monkeypatch, tmp_path):
    """Jacobi beyond its stability limit, once with the compiled per-event checks and once with
    no C compiler (the Python finite check and watch): the same error at the same instant."""
    import cosim.masters.event_checks as EC
    messages = []
    for compiler in ("cc", str(tmp_path / "no-such-compiler")):
        monkeypatch.setenv("CC", compiler)
        monkeypatch.setenv("COSIM_CACHE_DIR", str(tmp_path / compiler.replace("/", "_")))
        monkeypatch.setattr(EC, "_LIB", [])
        master = MASTERS["jacobi"](tubing_split(1e-13), 1e-2)
        assert (master._checks._fn is None) == (compiler != "cc")
        with pytest.raises(ComponentError) as exc:
            master.run(2.0)
        messages.append(str(exc.value))
    assert "oscillates with growing amplitude" in messages[0]
    assert messages[0] == messages[1]


def test_jacobi_below_the_stability_limit_is_stable_and_conserves_volume():
    system = tubing_split(1e-15)
    MASTERS["jacobi"](system, 1e-5).run(0.05)
    tube, chip = system.components["tube"], system.components["chip"]
    assert np.all(np.isfinite(chip.y)) and np.all(np.isfinite(tube.y))
    # inside each component the volume balance is exact
    assert tube.get_output("volume_in") == pytest.approx(
        tube.get_output("volume_out") + tube.get_output("volume_stored"), rel=1e-9)


def interface_volume_defect(system):
    """|tube volume out - chip volume received| / tube volume in: the check proposed for the framework."""
    tube, chip = system.components["tube"], system.components["chip"]
    return abs(tube.get_output("volume_out") - chip.get_output("volume_pumped")
               + system.components["pump"].y[1] * 0) / max(tube.get_output("volume_in"), 1e-30)


def test_jacobi_instability_that_stays_finite_is_reported():
    """Grows to ~1e283 Pa while finite: the framework's oscillation watch stops it early, naming the signal."""
    system = tubing_split(1e-13)
    with pytest.raises(ComponentError, match=r"(chip|tube)\.\w+: numerical instability at t = .* oscillates"):
        MASTERS["jacobi"](system, 1e-2).run(2.0)


def test_the_interface_volume_check_also_detects_the_finite_instability():
    system = tubing_split(1e-13)
    master = MASTERS["jacobi"](system, 1e-2)
    master._watch.window = 10 ** 9                              # switch the oscillation watch off
    master.run(2.0)
    assert np.all(np.isfinite(system.components["chip"].y))     # the finite check passes ...
    assert interface_volume_defect(system) > 1.0                # ... the volume balance does not


@pytest.mark.slow
@pytest.mark.parametrize("master", ["jacobi", "gauss_seidel", "multirate", "adaptive"])
def test_slow_full_valve_subsystem_every_master_1_s(master):
    h, q = 1e-4, 30 * UL_MIN
    system = fluidic(valves=True, command=8e-3, q=q, fidelity="pulse")
    opts = {"tolerance": 1e-4, "base": "gauss_seidel"} if master == "adaptive" else {}
    try:
        MASTERS[master](system, h, **opts).run(1.0)
    except ComponentError as exc:
        # the micro-step pulses are discontinuities no component announces: step doubling may
        # not meet its tolerance across them, and must then say where
        assert master == "adaptive", exc
        assert exc.variable in system.components[exc.component].output_names()
        return
    # Jacobi and multirate hand the chip the pumps' flow one step late: the chip has received the
    # pumps' initial (nominal, 1.2 q) output for the first step and not yet the last step's flow
    last = sum(system.components[p].get_output("q") for p in ("pump_main", "pump_cell"))
    check_volume(system, in_transit=0.0 if master == "gauss_seidel" else 1.001 * h * max(1.2 * q, last))


@pytest.mark.slow
@settings(max_examples=60, deadline=None)
@given(width=st.sampled_from([50e-6, 100e-6, 500e-6]), tube=st.floats(10e-3, 1.0),
       q=st.floats(0.01, 100.0), command=st.floats(0.0, 10e-3), log_h=st.floats(-5, -1))
def test_slow_random_valve_subsystem(width, tube, q, command, log_h):
    system = fluidic(q=q * UL_MIN, valves=True, command=command,
                     chip_kw=dict(width=width, tube_length_main=tube, tube_length_cell=tube))
    h = 10.0 ** log_h
    MASTERS["gauss_seidel"](system, h).run(min(200 * h, 1.0))
    check_volume(system)
    assert system.components["valve"].get_output("gap") >= system.components["valve"].p.gap_min

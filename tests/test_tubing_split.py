"""The tubing as its own component (PiTubing feeding PressureFedChip) is the lumped network of
ChipNetwork (``include_tubing``): analytic RC answers, the same step response, volume across the
interface, the bubble's compliance in the tubing, and the lumped view commissioning uses."""
import math

import numpy as np
import pytest

from components.device import LUMPED_STRETCHER, STRETCHER, lumped
from components.fluidics.bubble import TubingBubble
from components.fluidics.chip import ChipNetwork, CompliantChipNetwork, PressureFedChip
from components.fluidics.pumps import SyringePump
from components.fluidics.tubing import PiTubing
from cosim.errors import ScenarioError
from cosim.masters import MASTERS
from cosim.scenario import resolve_scenario, si_parameters
from cosim.system import Connection, System

UL_MIN = 1e-9 / 60
TUBE_KEYS = {"length": "tube_length_main", "inner_diameter": "tube_inner_diameter",
             "outer_diameter": "tube_outer_diameter", "youngs_modulus": "tube_youngs_modulus",
             "poisson": "tube_poisson", "ends": "tube_ends", "viscosity": "viscosity",
             "syringe_compliance": "syringe_compliance_main", "air_volume": "air_volume_main", "p_atm": "p_atm"}


def test_pi_tubing_defaults_are_the_chip_networks():
    """components.device:lumped copies only the tubing parameters a scenario writes."""
    tube = {v.name: v.start for v in PiTubing.variables}
    chip = {v.name: v.start for v in ChipNetwork.variables}
    for key, chip_key in TUBE_KEYS.items():
        assert tube[key] == chip[chip_key], key


def test_one_segment_closed_end_two_node_answer():
    """One Pi section, q_out = 0, pump-end compliance C_s + C/2, far end C/2, step q: the far
    node charges with tau = R C1 C0 / (C0 + C1) (C R / 2 as C_s grows), the stored volume is q t."""
    for Cs_per_C in (0.0, 1e3):
        tube = PiTubing("t", length=0.5, syringe_compliance=0.0)
        C, R = tube.C_wall, tube.R
        Cs = Cs_per_C * C
        tube = PiTubing("t", length=0.5, syringe_compliance=Cs)
        C0, C1 = C / 2 + Cs, C / 2
        tau = R * C0 * C1 / (C0 + C1)
        if Cs_per_C:
            assert tau == pytest.approx(C * R / 2, rel=1e-3)
        assert tube.time_constants()[1] == pytest.approx(tau, rel=1e-12)    # [0]: the storage mode (inf)
        q = 30 * UL_MIN
        tube.set_inputs({"q_in": q, "q_out": 0.0})
        tube.do_step(0.0, tau)
        y = tube.get_outputs()
        # p0 - p1 = q R C1 / (C0 + C1) (1 - e^-t/tau);  C0 p0 + C1 p1 = q t
        d = q * R * C1 / (C0 + C1) * (1 - math.exp(-1.0))
        mean = q * tau
        p1 = (mean - C0 * d) / (C0 + C1)
        assert y["p_in"] - y["p_out"] == pytest.approx(d, rel=1e-9)
        assert y["p_out"] == pytest.approx(p1, rel=1e-9)
        assert y["volume_stored"] == pytest.approx(q * tau, rel=1e-12)
        assert y["volume_in"] == pytest.approx(q * tau, rel=1e-14)


def test_segments_converge_to_the_uniform_line():
    """N Pi sections: the slowest closed-end mode of a uniform RC line with both ends open to
    flow (no syringe) is tau = R C / pi^2, approached as N grows (second order in 1/N)."""
    errs = []
    for n in (4, 8, 16):
        tube = PiTubing("t", n_segments=n, syringe_compliance=0.0)
        exact = tube.R * tube.C_wall / math.pi ** 2
        errs.append(abs(tube.time_constants()[1] / exact - 1))   # [0] is the infinite (storage) mode
    assert errs[0] / errs[1] == pytest.approx(4, rel=0.05) and errs[1] / errs[2] == pytest.approx(4, rel=0.05)


def _pumps(q_main, q_cell):
    return {"pump_main": SyringePump("pump_main", profile=f"{q_main} m^3/s", fidelity="mean"),
            "pump_cell": SyringePump("pump_cell", profile=f"{q_cell} m^3/s", fidelity="mean")}


def split_system(q_main=1 * UL_MIN, q_cell=0.2 * UL_MIN, air=0.0, bubble=None, **chip):
    comps = _pumps(q_main, q_cell)
    comps["tubing_main"] = PiTubing("tubing_main", syringe_compliance=0.0, air_volume=air)
    comps["tubing_cell"] = PiTubing("tubing_cell", syringe_compliance=0.0)
    comps["chip"] = PressureFedChip("chip", width=100e-6, **chip)
    conns = [Connection("pump_main.q", "tubing_main.q_in"), Connection("pump_cell.q", "tubing_cell.q_in"),
             Connection("tubing_main.p_out", "chip.p_main"), Connection("tubing_cell.p_out", "chip.p_cell"),
             Connection("chip.q_in_main", "tubing_main.q_out"), Connection("chip.q_in_cell", "tubing_cell.q_out")]
    if bubble is not None:
        comps["bubble"] = TubingBubble("bubble", volume=bubble)
        conns += [Connection("bubble.compliance", "tubing_main.compliance"),
                  Connection("tubing_main.p_in", "bubble.p_gauge")]
    return System(comps, conns)


def lumped_system(q_main=1 * UL_MIN, q_cell=0.2 * UL_MIN, air=0.0, bubble=None, **chip):
    comps = _pumps(q_main, q_cell)
    cls = ChipNetwork if bubble is None else CompliantChipNetwork
    comps["chip"] = cls("chip", width=100e-6, syringe_compliance_main=0.0, syringe_compliance_cell=0.0,
                        air_volume_main=air, **chip)
    conns = [Connection("pump_main.q", "chip.q_main"), Connection("pump_cell.q", "chip.q_cell")]
    if bubble is not None:
        comps["bubble"] = TubingBubble("bubble", volume=bubble)
        conns += [Connection("bubble.compliance", "chip.compliance_main"),
                  Connection("chip.p_pump_main", "bubble.p_gauge")]
    return System(comps, conns)


SIGNALS = ("p_inlet", "p_centre", "p_valve_left", "q_outlet_left", "q_outlet_right", "strain_rate",
           "y_stagnation", "volume_out")


def _run(system, master, T, step, **kw):
    MASTERS[master](system, step, **kw).run(T)
    return system


@pytest.mark.parametrize("air", [0.0, 1e-9])
def test_split_step_response_is_the_lumped_one_to_the_solver_tolerance(air):
    """Pump step into the split network (hybrid, one ODE) and into the lumped ChipNetwork
    (its exact exponential): outputs agree to the hybrid tolerance, at times around both
    RC modes (0.16 s and 1 s; with 1 uL of air ~10 s) and at steady state."""
    tol, times = 1e-8, (0.05, 0.3, 2.0)
    split = split_system(air=air)
    seen = {}
    MASTERS["hybrid"](split, 0.05, tolerance=tol).run(
        times[-1], on_step=lambda t: seen.update({round(t, 9): [split.components["chip"].get_output(s) for s in SIGNALS]
                                                  + [split.components["tubing_main"].get_output("p_in")]}))
    chip = lumped_system(air=air).components["chip"]
    # the pumps' delivered flow (their step quantisation makes it 6e-5 above the set flow)
    chip.set_inputs({"q_main": split.components["pump_main"].get_output("q"),
                     "q_cell": split.components["pump_cell"].get_output("q")})
    t = 0.0
    for T in times:
        chip.do_step(t, T - t)
        t = T
        expected = [chip.get_output(s) for s in SIGNALS] + [chip.get_output("p_pump_main")]
        for name, a, b in zip(SIGNALS + ("p_pump_main",), seen[T], expected):
            assert a == pytest.approx(b, rel=30 * tol, abs=1e-30), (T, name)


def test_volume_is_conserved_across_the_interface():
    """What the tubing delivers is the chip's inflow; pumped = out + stored over tubings and
    chip, with the membranes' swept volume (here none).  Exact steppers (Gauss-Seidel): each
    component's own balance to round-off; hybrid: the interface to the solver's tolerance."""
    system = _run(split_system(air=1e-9), "gauss_seidel", 0.2, 1e-3)
    c = system.components
    for side in ("main", "cell"):
        t = c[f"tubing_{side}"]
        assert t.get_output("volume_in") == pytest.approx(t.get_output("volume_out") + t.get_output("volume_stored"),
                                                          rel=1e-12)
    ch = c["chip"]
    assert ch.get_output("volume_pumped") == pytest.approx(ch.get_output("volume_out") + ch.get_output("volume_stored"),
                                                           rel=1e-12)
    system = _run(split_system(air=1e-9), "hybrid", 0.5, 0.05, tolerance=1e-9)
    c = system.components
    delivered = c["tubing_main"].get_output("volume_out") + c["tubing_cell"].get_output("volume_out")
    assert delivered == pytest.approx(c["chip"].get_output("volume_pumped"), rel=1e-12)   # same states integrated
    pumped = c["tubing_main"].get_output("volume_in") + c["tubing_cell"].get_output("volume_in")
    stored = sum(c[n].get_output("volume_stored") for n in ("tubing_main", "tubing_cell", "chip"))
    q = c["pump_main"].get_output("q") + c["pump_cell"].get_output("q")
    assert pumped == pytest.approx(q * 0.5, rel=1e-9)
    assert pumped == pytest.approx(c["chip"].get_output("volume_out") + stored, rel=1e-8)


def test_bubble_in_the_tubing_is_the_bubble_in_the_lumped_chip():
    """TubingBubble's C(p) at the pump end: the split network (bubble on tubing_main) gives the
    lumped CompliantChipNetwork's answer to the tolerance, and the bubble (100 uL, C = V/p_atm =
    1e-12 m^3/Pa, 6x the tube wall's) slows the response (tau ~ R_chip C_air is seconds: the inlet pressure at 0.3 s is well below the bubble-free one)."""
    tol = 1e-8
    T = 0.3
    runs = [_run(make(bubble=1e-7), "hybrid", T, 0.01, tolerance=tol) for make in (split_system, lumped_system)]
    for s in SIGNALS:
        a, b = (r.components["chip"].get_output(s) for r in runs)
        assert a == pytest.approx(b, rel=30 * tol), s
    split, lump = runs
    assert split.components["tubing_main"].get_output("p_in") == pytest.approx(
        lump.components["chip"].get_output("p_pump_main"), rel=30 * tol)
    assert split.components["bubble"].get_output("compliance") == lump.components["bubble"].get_output("compliance")
    no_bubble = _run(split_system(), "hybrid", T, 0.01, tolerance=tol)
    assert split.components["chip"].get_output("p_inlet") < 0.5 * no_bubble.components["chip"].get_output("p_inlet")


def test_split_device_has_no_algebraic_loop_and_composes():
    """The hybrid master composes the split network into one compiled block (a loop would not)."""
    m = MASTERS["hybrid"](split_system(), 0.05, tolerance=1e-6)
    assert m.compiled
    assert {"tubing_main", "tubing_cell", "chip"} <= set(m.block.names)


@pytest.mark.parametrize("make", [lambda: PiTubing("t", n_segments=3, air_volume=1e-9),
                                  lambda: PressureFedChip("chip", width=100e-6),
                                  lambda: PressureFedChip("chip", width=100e-6, chip_compliance=1e-14)])
def test_casadi_forms_are_the_numpy_forms(make):
    comp = make()
    f = comp.casadi_form()
    rng = np.random.default_rng(3)
    for _ in range(50):
        x = rng.normal(0, 10, len(comp.x)) * np.asarray(comp.state_nominal())
        u = comp.u.copy()
        if isinstance(comp, PiTubing):
            u[:] = rng.normal(0, 2e-11, 3)
            u[2] = abs(u[2]) * 1e-2
        else:
            u[0:2] = rng.uniform(0, 30, 2)
            u[2:4] = rng.uniform(1e-7, 2e-4, 2)
            u[4:6] = rng.normal(0, 1e-11, 2)
        dx, y = (np.asarray(v).ravel() for v in f(0.0, x, u))
        dx_np, y_np = comp.derivatives(0.0, x, u), comp.outputs(0.0, x, u)
        assert np.all(np.abs(dx - dx_np) <= 1e-11 * np.maximum(np.abs(dx_np), 1e-9 * np.max(np.abs(dx_np))))
        assert np.all(np.abs(y - y_np) <= 1e-11 * np.maximum(np.abs(y_np), 1e-30))


def test_pressure_fed_chip_inflow_is_the_lumped_chips_flow_at_the_same_inlet_pressures():
    """Steady state by hand: the lumped chip at a pump flow q has inlet pressures (p_m, p_c); the
    pressure-fed chip at those pressures draws exactly q and q_cell, with the same outputs."""
    lump = ChipNetwork("chip", width=100e-6)
    lump.set_inputs({"q_main": 1 * UL_MIN, "q_cell": 0.3 * UL_MIN, "gap_left": 30e-6, "gap_right": 25e-6})
    lump.do_step(0.0, 1e3)
    pm = lump.get_output("p_inlet")
    pc = lump.x[list(lump.states).index("p_cell_in")]        # at steady state the inlet nodes' pressures
    fed = PressureFedChip("chip", width=100e-6)
    fed.set_inputs({"p_main": pm, "p_cell": pc, "gap_left": 30e-6, "gap_right": 25e-6})
    y = fed.get_outputs()
    assert y["q_in_main"] == pytest.approx(1 * UL_MIN, rel=1e-9)
    assert y["q_in_cell"] == pytest.approx(0.3 * UL_MIN, rel=1e-9)
    for s in ("p_centre", "q_outlet_left", "strain_rate", "x_stagnation", "p_chamber_right"):
        assert y[s] == pytest.approx(lump.get_output(s), rel=1e-9), s


def test_lumped_view_of_the_split_device_is_the_lumped_assembly():
    """Commissioning models the device on lumped(raw): the chip it builds from STRETCHER is
    LUMPED_STRETCHER's chip, parameter for parameter (SI), fed by the pumps."""
    raw = {"name": "x", "duration": "1 s", **{k: v for k, v in STRETCHER.items() if k != "setup"}}
    view = lumped(resolve_scenario(raw, []))
    ref = resolve_scenario({"name": "x", "duration": "1 s", **{k: v for k, v in LUMPED_STRETCHER.items()
                                                               if k != "setup"}}, [])
    assert si_parameters(view, "chip") == si_parameters(ref, "chip")
    assert "tubing_main" not in view["components"] and "tubing_cell" not in view["components"]
    assert sorted(map(tuple, view["connections"])) == sorted(map(tuple, ref["connections"]))


@pytest.mark.parametrize("override, key", [({"tubing_main": {"parameters": {"n_segments": 4}}},
                                            "components.tubing_main.parameters.n_segments"),
                                           ({"tubing_cell": {"parameters": {"outer_diameter": "3 mm"}}},
                                            "components.tubing_cell.parameters.outer_diameter"),
                                           ({"tubing_main": {"parameters": {"viscosity": "2 mPa*s"}}},
                                            "components.tubing_main.parameters.viscosity")])
def test_lumped_view_refuses_a_tubing_the_lumped_network_cannot_hold(override, key):
    raw = {"name": "x", "duration": "1 s", **{k: v for k, v in STRETCHER.items() if k != "setup"}}
    for name, spec in override.items():
        raw["components"] = {**raw["components"], name: {**raw["components"][name],
                                                          "parameters": {**raw["components"][name]["parameters"],
                                                                         **spec["parameters"]}}}
    with pytest.raises(ScenarioError) as exc:
        lumped(resolve_scenario(raw, []))
    assert key in str(exc.value)

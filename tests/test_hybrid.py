"""The event-driven hybrid master (issue 14): tolerance met against exact solutions, a stiff
two-way coupling that fixed-step co-simulation cannot carry, state events located by root
finding, discrete components stepped only when there is work, rollback through FMU state."""
import numpy as np
import pytest

from cosim.component import ComponentError, DiscreteComponent, Status
from cosim.examples.bouncing_ball import BouncingBall, impact_times
from cosim.examples.oscillator import MassOne, MassTwo, exact_solution
from cosim.examples.stiff_damper import HydraulicDamper, Mass
from cosim.examples.stiff_damper import exact_solution as damper_exact
from cosim.masters import MASTERS
from cosim.system import Connection, System
from cosim.variables import input, output, parameter
from components.signals import VoltageProfile


def oscillator():
    return System({"m1": MassOne("m1"), "m2": MassTwo("m2")},
                  [Connection("m2.F_c", "m1.F_c"), Connection("m1.x1", "m2.x1"), Connection("m1.v1", "m2.v1")])


def stiff_pair():
    return System({"mass": Mass("mass"), "damper": HydraulicDamper("damper")},
                  [Connection("mass.v", "damper.v"), Connection("damper.F", "mass.F")])


@pytest.mark.parametrize("method", ["Radau", "Rodas"])
@pytest.mark.parametrize("tol", [1e-2, 1e-3, 1e-4, 1e-5, 1e-6])
def test_oscillator_global_error_meets_the_tolerance(tol, method):
    """Global error of every state at 3 s (about 6 periods of the fast mode) <= 3 tol."""
    system = oscillator()
    m = MASTERS["hybrid"](system, 0.1, tolerance=tol, method=method)
    trace = []
    m.run(3.0, on_step=lambda t: trace.append((t, np.r_[system.components["m1"].x, system.components["m2"].x])))
    t = np.array([r[0] for r in trace])
    X = np.array([r[1] for r in trace])
    err = np.max(np.abs(X - exact_solution(t)))   # states of magnitude ~1 (x1_0 = 1 m)
    assert err <= 3 * tol, err / tol
    assert m.solver_steps < 40 * np.log10(1 / tol) ** 2 + 100   # work grows with log(1/tol)


def test_work_grows_as_the_tolerance_tightens():
    steps = []
    for tol in (1e-2, 1e-4, 1e-6):
        m = MASTERS["hybrid"](oscillator(), 0.1, tolerance=tol)
        m.run(1.0)
        steps.append(m.solver_steps)
    assert steps[0] < steps[1] < steps[2]
    # order 5 (Radau IIA): steps grow like tol^(-1/(p+1)) -> x 100^(1/6) ~ 2.2 per two decades
    assert 1.3 < steps[2] / steps[1] < 4.0


def test_rodas_steps_grow_as_an_order_4_method():
    """RODAS4's error estimate is O(h^4): steps grow like tol^(-1/4), x 100^(1/4) = 3.2 per two
    decades (order 5: 2.5, order 3: 4.6); measured 3.0 on the oscillator."""
    steps = []
    for tol in (1e-4, 1e-6):
        m = MASTERS["hybrid"](oscillator(), 0.1, tolerance=tol, method="Rodas")
        m.run(1.0)
        steps.append(m.solver_steps)
    assert 2.7 < steps[1] / steps[0] < 3.8, steps


def test_stiff_two_way_coupling_gauss_seidel_cannot_carry_it():
    with pytest.raises(ComponentError):
        MASTERS["gauss_seidel"](stiff_pair(), 1e-3).run(0.05)


@pytest.mark.parametrize("method", ["Radau", "Rodas"])
@pytest.mark.parametrize("tol", [1e-3, 1e-6])
def test_stiff_two_way_coupling_is_integrated_to_tolerance(tol, method):
    """tau = m / (A_p^2 R) = 1 us, R C = 0.1 us, spring mode 10 ms: hybrid at 1 ms exchange."""
    system = stiff_pair()
    m = MASTERS["hybrid"](system, 1e-3, tolerance=tol, method=method)
    rows = []
    m.run(0.05, on_step=lambda t: rows.append((t, *system.components["mass"].x, *system.components["damper"].x)))
    rows = np.array(rows)
    exact = damper_exact(rows[:, 0])
    scale = np.max(np.abs(exact), axis=0)
    assert np.max(np.abs(rows[:, 1:] - exact) / scale) <= 3 * tol
    assert m.solver_steps < 500          # implicit: the step is not limited by the 1 us mode


@pytest.mark.parametrize("method", ["Radau", "Rodas"])
def test_bouncing_ball_impacts_are_located_to_1e_9_s(method):
    ball = BouncingBall("b")
    m = MASTERS["hybrid"](System({"b": ball}, []), 0.5, tolerance=1e-6, method=method)
    m.run(3.5)
    expected = impact_times(len(ball.impacts))
    assert len(ball.impacts) >= 5
    assert np.max(np.abs(np.array(ball.impacts) - expected)) < 1e-9


@pytest.mark.parametrize("grid", [1, 4])
def test_cvodes_redoes_an_interval_with_a_state_event_by_radau(grid):
    """``method: CVODES`` checks the indicators on its output grid; an interval where one
    changes sign is redone by Radau with root finding, so no impact is lost and each is located
    on the integrated trajectory, not at a grid point (12.5-50 ms apart): within 3e-5 s of the
    exact time at tolerance 1e-6 (CVODES's trajectory: 2e-7 s at the first impact, growing
    through the velocities); only those intervals are redone, the rest are one CVODES call each."""
    ball = BouncingBall("b")
    m = MASTERS["hybrid"](System({"b": ball}, []), 0.05, tolerance=1e-6, method="CVODES", event_grid=grid)
    m.run(3.5)
    expected = impact_times(20)
    expected = expected[expected < 3.5]
    assert len(ball.impacts) == len(expected) >= 5
    assert np.max(np.abs(np.array(ball.impacts) - expected)) < 3e-5
    assert m.redone_intervals == len(ball.impacts)
    assert m.cvodes_intervals >= 3.5 / 0.05 - 2 * len(ball.impacts)


class Hold(DiscreteComponent):
    """Sample-and-hold: y = u at each sample (time invariant: same u, same y)."""

    idle_if_inputs_unchanged = True
    variables = (parameter("period", "s", 1e-3, "sample period"), input("u", "V", 0.0, "input"),
                 output("y", "V", 0.0, "held value", type="real"))

    def setup(self):
        self.sample_period = self.p.period
        self.count = 0

    def sample(self, t_k, u):
        self.count += 1
        self.y[0] = u[0]


class Counter(Hold):
    idle_if_inputs_unchanged = False


def test_a_discrete_component_with_unchanged_inputs_is_not_stepped():
    src = VoltageProfile("src", profile=[{"t": "0 s", "v": "1 V"}, {"t": "50 ms", "v": "2 V"}])
    hold, counter = Hold("hold"), Counter("counter")
    system = System({"src": src, "hold": hold, "counter": counter},
                    [Connection("src.command", "hold.u"), Connection("src.command", "counter.u")])
    m = MASTERS["hybrid"](system, 1e-2)
    m.run(0.1)
    assert hold.count == 2                  # t = 0 and the change at 50 ms
    assert counter.count == 101             # every 1 ms sample, 0 .. 100 ms inclusive
    assert hold.y[0] == 2.0 and counter.y[0] == 2.0
    assert m.stats.component_steps["hold"] == 2


def test_discrete_event_reaches_the_plant_without_delay():
    """A hold sampling a step at t = 25 ms drives a mass: the force starts exactly at 25 ms."""
    src = VoltageProfile("src", profile=[{"t": "0 s", "v": "0 V"}, {"t": "25 ms", "v": "1 V"}])

    class ForceHold(Hold):
        variables = (parameter("period", "s", 5e-3, "sample period"), input("u", "V", 0.0, "input"),
                     output("y", "N", 0.0, "force"))

    m1 = MassOne("m1", x1_0=0.0, k1=0.0)
    system = System({"src": src, "hold": ForceHold("hold"), "m1": m1},
                    [Connection("src.command", "hold.u"), Connection("hold.y", "m1.F_c")])
    MASTERS["hybrid"](system, 1e-2, tolerance=1e-8).run(0.1)
    # x = F (t - t0)^2 / 2 with t0 = 25 ms (the sample at 25 ms sees the step)
    assert m1.x[0] == pytest.approx(0.5 * 0.075 ** 2, rel=1e-6)


def test_a_held_input_reaches_the_plant_at_the_next_hold_instant():
    """A force written at 25 ms into an input held every 10 ms (a DAC) acts from 30 ms on:
    x = F (t - 30 ms)^2 / 2; without the hold from 25 ms."""
    class HeldMass(MassOne):
        def held_inputs(self):
            return {"F_c": 10e-3}

    class ForceHold(Hold):
        variables = (parameter("period", "s", 1e-3, "sample period"), input("u", "V", 0.0, "input"),
                     output("y", "N", 0.0, "force"))

    for cls, t0 in ((HeldMass, 0.030), (MassOne, 0.025)):
        src = VoltageProfile("src", profile=[{"t": "0 s", "v": "0 V"}, {"t": "25 ms", "v": "1 V"}])
        m1 = cls("m1", x1_0=0.0, k1=0.0)
        system = System({"src": src, "hold": ForceHold("hold"), "m1": m1},
                        [Connection("src.command", "hold.u"), Connection("hold.y", "m1.F_c")])
        MASTERS["hybrid"](system, 1e-2, tolerance=1e-8).run(0.1)
        assert m1.x[0] == pytest.approx(0.5 * (0.1 - t0) ** 2, rel=1e-6)


def test_a_discrete_reading_between_solver_steps_sees_a_fast_transient_settled():
    """After 0.2 s at rest (the solver's step grown long), a discrete force step at 0.2 s drives
    a fast relaxation (modes 1 us and 0.1 ms); a sampler reading at 0.202 s must see the
    settled F / k.  (This toy passes also with the former dense-output reads, whose restart
    step was rejected here; the main-job failure they caused is isolated in BENCHMARKS.md.)"""
    class Step(DiscreteComponent):
        variables = (input("u", "V", 0.0, "unused"), output("y", "N", 0.0, "force"))
        sample_period = 1e-3

        def sample(self, t_k, u):
            self.y[0] = 1.0 if t_k >= 0.2 - 1e-9 else 0.0

    class Reader(Counter):
        variables = (parameter("period", "s", 1e-3, "sample period"), input("u", "m", 0.0, "input"),
                     output("y", "m", 0.0, "position read"))

    m1 = MassOne("m1", x1_0=0.0, k1=10.0, d1=1e-3, m1=1e-9)   # overdamped: -d/m = -1e6, -k/d = -1e4 1/s
    reader = Reader("reader", period=202e-3)
    system = System({"step": Step("step"), "m1": m1, "reader": reader},
                    [Connection("step.y", "m1.F_c"), Connection("m1.x1", "reader.u")])
    MASTERS["hybrid"](system, 0.1, tolerance=1e-4).run(0.25)
    assert reader.count == 2                                # t = 0 and 0.202 s
    assert reader.y[0] == pytest.approx(0.1, rel=1e-3)      # F / k, settled to exp(-20)


def test_guards_against_a_step_that_does_not_advance_and_unbounded_step_counts():
    m = MASTERS["hybrid"](oscillator(), 0.1)
    m.initialize(1e6)
    with pytest.raises(ComponentError, match="does not advance time"):
        m.advance(1e6, 1e-12)
    m = MASTERS["hybrid"](oscillator(), 0.1, tolerance=1e-8, max_steps=20)
    with pytest.raises(ComponentError, match="max_steps"):
        m.run(1.0)


class Flaky(MassOne.__mro__[2]):  # Component: co-simulation only
    """Passes x1 through; rejects (DISCARD) the first attempt of every step longer than ``h_max``."""

    variables = (parameter("h_max", "s", 4e-3, "longest step accepted at first try"),
                 input("x", "m", 0.0, "in"), output("y", "m", 0.0, "out"))

    discards: dict = {}   # outside the component's state: a rollback must not undo the count

    def setup(self):
        self.val = 0.0

    def _do_step(self, t, dt):
        if dt > self.p.h_max and self.discards.get(id(self), 0) < 3:
            self.discards[id(self)] = self.discards.get(id(self), 0) + 1
            return Status.DISCARD
        self.val = float(self.u[0] + self.du[0] * dt)

    def _update_outputs(self):
        self.y[0] = getattr(self, "val", 0.0)


def _fmu_system(build_dir, flaky_h_max):
    from cosim.fmu import fmu_component
    from fmus import export
    path = export.build_fmu("cosim.examples.oscillator:MassTwo", build_dir)
    comps = {"m1": MassOne("m1"), "m2": fmu_component("m2", path, {}),
             "flaky": Flaky("flaky", h_max=flaky_h_max)}
    links = [Connection("m2.F_c", "m1.F_c"), Connection("m1.x1", "m2.x1"), Connection("m1.v1", "m2.v1"),
             Connection("m1.x1", "flaky.x")]
    return System(comps, links), comps


def test_rollback_with_an_fmu_inside_a_hybrid_run(tmp_path):
    """m2 is an FMU (co-simulation only), m1 is co-integrated; a flaky component forces three
    rollbacks, which must restore the FMU (fmi2SetFMUstate) so the run matches one without."""
    results = []
    for h_max in (1.0, 1e-3):   # 1.0: never discards; 1e-3: the first three 2 ms steps are rejected
        system, comps = _fmu_system(tmp_path, h_max)
        m = MASTERS["hybrid"](system, 2e-3, tolerance=1e-8)
        try:
            m.run(0.5)
            results.append((np.r_[comps["m1"].x, comps["m2"].get_output("x2")], m.stats))
        finally:
            comps["m2"].close()
    (clean, s0), (rolled, s1) = results
    assert s0.rollbacks == 0 and s1.rollbacks == 3
    exact = exact_solution(0.5)[0]
    # the first-order hold of the FMU's force costs O(h); a rollback that failed to restore the
    # FMU would have advanced it twice over the rejected steps (an error of order 1)
    assert np.max(np.abs(clean - exact[[0, 1, 2]]) / [1.0, 15.0, 1.0]) < 0.02   # x ~ 1 m, v ~ 15 m/s
    assert np.max(np.abs(rolled - clean)) < 1e-3


def _run_fluidic_valve_bench(master: str, duration: str = "40 ms"):
    """bench_fluidic_valve.yaml (pumps + chip + two valves) under ``master``, completed."""
    from pathlib import Path
    from cosim.run import run_scenario
    from cosim.scenario import read_scenario
    scenario = Path(__file__).resolve().parents[1] / "scenarios" / "bench_fluidic_valve.yaml"
    spec, raw = read_scenario(scenario, [f"duration={duration}", master])
    out = run_scenario(spec, raw, progress=False, plots=False)
    assert out.complete, out.error
    return out


@pytest.mark.parametrize("method", ["Radau", pytest.param("Rodas", marks=pytest.mark.slow)])   # Rodas: 7 s loaded
def test_hybrid_equals_the_monolithic_reference_on_the_fluidic_valve_bench(method):
    """Pumps + chip + two valves, the left one driven shut from 20 ms: hybrid at 1e-4 against
    the monolithic solve at 1e-8 (both co-integrate; error per signal relative to its range).
    Rodas runs the compiled block with its exact dF/dt (the pumps' and valves' profiles)."""
    from components.studies.benchmarks import FLUIDIC_SIGNALS, errors
    run = _run_fluidic_valve_bench
    ref = run("master={type: monolithic, step: 1 ms, rtol: 1e-8}")
    hyb = run("master={type: hybrid, step: 1 ms, tolerance: 1e-4, method: %s}" % method)
    gs = run("master={type: gauss_seidel, step: 1 ms}")
    e_h = max(errors(hyb.arrays, ref.arrays, FLUIDIC_SIGNALS).values())
    e_gs = max(errors(gs.arrays, ref.arrays, FLUIDIC_SIGNALS).values())
    assert e_h <= 3e-4, e_h
    assert e_gs > 10 * e_h       # the reference resolves what the 1 ms coupling misses


@pytest.mark.slow
@pytest.mark.parametrize("tol", [1e-3, 1e-5])
def test_cvodes_meets_its_tolerance_on_the_fluidic_valve_bench(tol):
    """hybrid with ``method: CVODES`` (one cold-started CVODES solve per communication interval)
    against the monolithic solve at 1e-8 on pumps + chip + two valves: error <= 3 x tolerance.
    A block without a compiled form (the numpy path) is refused before the run."""
    from components.studies.benchmarks import FLUIDIC_SIGNALS, errors
    run = _run_fluidic_valve_bench
    ref = run("master={type: monolithic, step: 1 ms, rtol: 1e-8}")
    cv = run("master={type: hybrid, step: 1 ms, tolerance: %g, method: CVODES}" % tol)
    assert max(errors(cv.arrays, ref.arrays, FLUIDIC_SIGNALS).values()) <= 3 * tol
    from cosim.errors import ScenarioError
    with pytest.raises(ScenarioError, match="CVODES"):
        run("master={type: hybrid, step: 1 ms, method: CVODES, compiled: false}", "1 ms")


@pytest.mark.slow
@pytest.mark.parametrize("tol", [1e-2, 1e-3])
def test_cvodes_applies_the_pulse_pumps_micro_steps(tol):
    """Over 150 ms the pulse pumps take micro-steps (block time events that re-set the step
    count).  CVODES, one solve per interval, must apply them at the interval's end as Radau
    does: error <= 3 tol against the monolithic solve (without: 0.074 at both tolerances).
    At 1e-4 and 1e-5 a floor of 8e-4 / 3e-4 remains (issue 14, BENCHMARKS.md)."""
    from components.studies.benchmarks import FLUIDIC_SIGNALS, errors
    run = _run_fluidic_valve_bench
    ref = run("master={type: monolithic, step: 1 ms, rtol: 1e-8}", "150 ms")
    cv = run("master={type: hybrid, step: 1 ms, tolerance: %g, method: CVODES}" % tol, "150 ms")
    assert max(errors(cv.arrays, ref.arrays, FLUIDIC_SIGNALS).values()) <= 3 * tol

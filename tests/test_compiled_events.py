"""The block's discrete updates as data in the compiled loop (cosim.masters.compiled_events): a run
with them in C equals the Python loop to the bit (event times, states, outputs, the recorded
series), on random command schedules; components that do not opt in keep the Python loop."""
import casadi as ca
import numpy as np
import pytest

from cosim.component import ContinuousComponent, DiscreteComponent, Status
from cosim.masters import MASTERS
from cosim.masters.compiled_events import LevelCounter, plan
from cosim.system import Connection, System
from cosim.variables import input, output
from components.fluidics.pumps import SyringePump

UL_MIN = 1e-9 / 60


class Schedule(DiscreteComponent):
    """Outputs ``values[k]`` from ``times[k]`` on (a controller's held set points at its own,
    irregular instants); set ``times`` and ``values`` after construction."""

    variables = (output("a", "m^3/s", 0.0, "flow set point"), output("b", "1", 0.0, "drive set point"))
    times, values = np.zeros(1), np.zeros((1, 2))

    def _do_step(self, t, dt):          # at its own instants, not on a sample grid
        return self.sample(t + dt, self.u)

    def sample(self, t_k, u):
        k = np.searchsorted(self.times, t_k, side="right") - 1
        self.y[:] = self.values[k] if k >= 0 else 0.0
        return Status.OK

    def next_event_time(self, t):
        later = self.times[self.times > t + 1e-12]
        return float(later[0]) if len(later) else None


class HeldLag(ContinuousComponent):
    """x' = (u - x) / tau with u held every ``period`` (a DAC's zero-order hold); y = x."""

    states = ("x",)
    variables = (input("u", "1", 0.0, "held drive"), output("y", "1", 0.0, "lagged drive"))
    period, tau = 1e-3, 2e-3

    def initial_state(self):
        return np.zeros(1)

    def derivatives(self, t, x, u):
        return np.array([(u[0] - x[0]) / self.tau])

    def outputs(self, t, x, u):
        return np.array([x[0]])

    def state_nominal(self):
        return np.ones(1)

    def held_inputs(self):
        return {"u": self.period}

    def casadi_form(self):
        t, x, u = ca.SX.sym("t"), ca.SX.sym("x", 1), ca.SX.sym("u", 1)
        return ca.Function("held_lag", [t, x, u], [(u - x) / self.tau, x])


class HeldPump(SyringePump):
    """The pump with its flow command held every 1 ms (its rate then changes at latches)."""

    def held_inputs(self):
        return {"q_command": 1e-3}


def _system(seed, fill=0.0, pump_class=SyringePump, phase=0.0):
    """A follow-mode pulse pump (its micro-steps a level counter) and a held lag driven by a random
    schedule: flows forward, backward and zero, commands changed at random instants (some at a
    hold instant exactly), the syringe emptied and refilled when ``fill`` is small."""
    rng = np.random.default_rng(seed)
    times = np.sort(np.concatenate([[0.0], rng.uniform(0, 0.3, 12), np.round(rng.uniform(0, 0.3, 3), 3)]))
    flows = rng.choice([-3.0, 0.0, 1.0, 4.0, 20.0], len(times)) * UL_MIN
    src = Schedule("src")
    src.times, src.values = times, np.c_[flows, rng.normal(0, 1, len(times))]
    pump = pump_class("pump", syringe_volume=250e-9, stroke=60e-3, mode="follow", fidelity="pulse",
                       seed=seed, fill_volume=fill, step_phase=phase)
    comps = {"src": src, "pump": pump, "lag": HeldLag("lag")}
    links = [Connection("src.a", "pump.q_command"), Connection("src.b", "lag.u")]
    return System(comps, links), pump


def _run(seed, block_events, fill=0.0, duration=0.35, pump_class=SyringePump, phase=0.0):
    system, pump = _system(seed, fill, pump_class, phase)
    m = MASTERS["hybrid"](system, 0.02, tolerance=1e-4, method="Rodas", block_events=block_events)
    rows = []
    m.run(duration, on_step=lambda t: rows.append(np.r_[t, system.output_vector(), pump.x, system.components["lag"].x]))
    return m, np.array(rows)


LEVEL = (250e-9 / 60e-3) * (3.175e-6 / 16)    # the pump's micro-step volume, as SyringePump.setup computes it


@pytest.mark.parametrize("seed, fill, pump_class, phase", [
    (1, 0.0, SyringePump, 0.0), (2, 0.0, SyringePump, 0.0), (3, 4e-12, SyringePump, 0.0),
    (4, 2.6e-12, SyringePump, 0.0), (5, 3 * LEVEL, SyringePump, 0.0), (6, 2 * LEVEL, SyringePump, 0.0),
    (5, 3 * LEVEL, HeldPump, 0.0), (7, 2 * LEVEL, HeldPump, 0.0), (1, 0.0, SyringePump, 0.4),
    (3, 4e-12, SyringePump, 0.7)])
def test_the_compiled_block_events_equal_the_python_loop(seed, fill, pump_class, phase):
    """Event times (every recorded instant), states and outputs bit-equal with and without the C
    loop, which took most of the steps: the micro-steps (forward and backward), the latches (of the
    lag's drive, and of the pump's own command for ``HeldPump``) and the steps at ``step``."""
    fast, rows_c = _run(seed, True, fill, pump_class=pump_class, phase=phase)
    slow, rows_py = _run(seed, False, fill, pump_class=pump_class, phase=phase)
    assert fast._plan is not None and slow._plan is None
    assert fast.block_event_steps > 0.5 * fast.stats.steps
    micro_steps = np.abs(np.diff(rows_c[:, -4])).sum()       # the pump's count state (x[1]; the lag's x last)
    assert micro_steps >= (20 if fill == 0 else 3)
    if fill:          # the syringe's end reached: the counter's upper limit acted (at a level exactly for
        assert rows_c[:, -5].max() >= fill      # 3 and 2 LEVEL: a reversal there counts the level as passed)
    assert rows_c.shape == rows_py.shape
    np.testing.assert_array_equal(rows_c, rows_py)
    assert fast.solver_steps == slow.solver_steps and fast.restarts == slow.restarts
    assert fast.block.nfev == slow.block.nfev and fast.stats.steps == slow.stats.steps


@pytest.mark.parametrize("phase", [0.0, 0.3, 0.75])
def test_the_pump_level_counter_is_its_next_event_time_and_time_event(phase):
    """The data the pump opts in with describe its own methods: the next micro-step from the
    closed form and the count after it, at random states and commands and micro-step phases
    (Python on the data)."""
    pump = SyringePump("p", syringe_volume=250e-9, stroke=60e-3, mode="follow", fidelity="pulse", fill_volume=3e-12,
                       step_phase=phase)
    kind = pump.compiled_time_event()
    assert isinstance(kind, LevelCounter) and kind.phase == phase
    rng = np.random.default_rng(0)
    for _ in range(500):
        x = np.array([rng.uniform(-0.2, 1.2) * pump.fill, rng.integers(-1, 6), 0.0, 0.0])
        u = np.array([rng.choice([-2.0, 0.0, 3.0]) * UL_MIN])
        t = rng.uniform(0, 5)
        pump.x, pump.u = x.copy(), u.copy()
        q = kind.gain * u[kind.rate_input]
        v = x[kind.value_state]
        if (v >= kind.upper and q > 0) or (v <= 0 and q < 0):
            q = 0.0
        n = x[kind.count_state]
        target = (n + 1 - kind.phase if q > 0 else n - kind.phase) * kind.level
        expected = None
        if q != 0 and 0 <= target <= kind.upper:
            s = (target - v) / kind.gain / q * kind.gain
            expected = t + s if s > 0 else None
        assert pump.next_event_time(t) == expected
        after = pump.time_event(t, x.copy(), u)
        if q != 0:
            c = min(max(v, 0.0), kind.upper) / kind.level + kind.phase
            n = np.ceil(c - kind.tol) - 1 if q < 0 else np.floor(c + kind.tol)
        assert after[kind.count_state] == n


def test_a_component_that_does_not_opt_in_keeps_the_python_loop():
    """A pump on a profile (breakpoints and ramps not given as data) and a run without a compiled
    loop have no event plan; the run is the same."""
    system, pump = _system(5)
    system.components["pump"] = pump = SyringePump("pump", syringe_volume=250e-9, stroke=60e-3, mode="profile",
                                                   profile="3 uL/min")
    system = System({"pump": pump, "lag": HeldLag("lag"), "src": system.components["src"]},
                    [Connection("src.b", "lag.u")])
    assert pump.compiled_time_event() is None
    m = MASTERS["hybrid"](system, 0.02, tolerance=1e-4, method="Rodas")
    assert plan(m) is None and m._plan is None
    m.run(0.1)
    assert pump.x[1] >= 3
    system2, _ = _system(5)
    assert MASTERS["hybrid"](system2, 0.02, tolerance=1e-4, method="Rodas", compiled_loop=False)._plan is None


@pytest.mark.slow
def test_the_main_job_records_the_same_arrays_with_the_block_events_in_c():
    """hold_and_ramp over the capture (frames, latches, micro-steps, the transport's hand-over):
    every recorded array and the summary equal with and without ``block_events``."""
    from cosim.run import run_scenario
    from cosim.scenario import read_scenario
    from components.studies.benchmarks import SCEN

    outs = []
    for flag in ("true", "false"):
        spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", ["duration=5 s", "components.camera.parameters.fidelity=ideal",
                                                                f"master.block_events={flag}"])
        outs.append(run_scenario(spec, raw, progress=False, plots=False))
    fast, slow = outs
    assert fast.stats["block_event_steps"] > 50 and fast.stats["settles_in_c"] > 0
    assert slow.stats["block_event_steps"] == slow.stats["settles_in_c"] == 0
    assert fast.summary["capture_time_s"] == slow.summary["capture_time_s"] is not None
    assert sorted(fast.arrays) == sorted(slow.arrays)
    for key in fast.arrays:
        np.testing.assert_array_equal(fast.arrays[key], slow.arrays[key], err_msg=key)
    assert {k: v for k, v in fast.summary.items() if k != "wall_time_s"} == \
        {k: v for k, v in slow.summary.items() if k != "wall_time_s"}


def test_a_nan_drive_stops_both_loops_at_the_same_instant_with_the_same_message():
    """A NaN set point (the held lag's drive): the rows before it equal, the finite check stops both
    runs at the event that produced it, naming its source (the C loop is never handed a NaN input)."""
    from cosim.component import ComponentError
    results = []
    for block_events in (True, False):
        system, _pump = _system(1)
        src = system.components["src"]
        src.values = src.values.copy()
        src.values[len(src.times) // 2, 1] = np.nan
        m = MASTERS["hybrid"](system, 0.02, tolerance=1e-4, method="Rodas", block_events=block_events)
        rows = []
        with pytest.raises(ComponentError) as err:
            m.run(0.35, on_step=lambda t: rows.append(np.r_[t, system.output_vector()]))
        results.append((str(err.value), np.array(rows)))
    assert results[0][0] == results[1][0] and results[0][0].startswith("src.b: output is not finite")
    np.testing.assert_array_equal(results[0][1], results[1][1])


def test_more_block_events_than_one_call_holds_continue_in_the_next_call():
    """One set point for the whole run: the micro-steps (~400 per s) fill the C loop's 64 rows; the
    next call continues, and the run equals the Python loop."""
    runs = []
    for block_events in (True, False):
        system, pump = _system(1)
        src = system.components["src"]
        src.times, src.values = np.array([0.0]), np.array([[20.0 * UL_MIN, 1.0]])
        m = MASTERS["hybrid"](system, 0.02, tolerance=1e-4, method="Rodas", block_events=block_events)
        rows = []
        m.run(0.3, on_step=lambda t: rows.append(np.r_[t, system.output_vector(), pump.x]))
        runs.append((m, np.array(rows)))
    (fast, rows_c), (_slow, rows_py) = runs
    assert fast.block_event_steps > fast._plan.capacity + 20
    np.testing.assert_array_equal(rows_c, rows_py)


@pytest.mark.parametrize("block_events", [True, False])
def test_a_command_written_just_after_a_hold_instant_waits_for_the_next_one(block_events):
    """The DAC latch's tolerance, 1e-9 T (``ContinuousBlock.latch``): a command written 0.5 ns
    (5e-7 T, T = 1 ms) after the hold instant 0.1 s is taken at the next one, 0.101 s, not at once:
    the lag's drive is 0 until then, so its state stays exactly 0, and it follows the exact
    1 - exp(-(t - 0.101) / tau) after.  With a tolerance of 1e-6 T the command was latched at
    0.1 s + 0.5 ns and the lag rose to 0.36 by 0.101 s."""
    src = Schedule("src")
    src.times, src.values = np.array([0.0, 0.1 + 5e-10]), np.array([[0.0, 0.0], [0.0, 1.0]])
    lag = HeldLag("lag")
    system = System({"src": src, "lag": lag}, [Connection("src.b", "lag.u")])
    m = MASTERS["hybrid"](system, 0.02, tolerance=1e-6, method="Rodas", block_events=block_events)
    rows = []
    m.run(0.103, on_step=lambda t: rows.append((t, lag.x[0])))
    rows = np.array(rows)
    assert np.any(np.abs(rows[:, 0] - (0.1 + 5e-10)) < 1e-15)      # the command's event was a master step
    before = rows[rows[:, 0] <= 0.101 - 1e-12]
    assert len(before) > 3 and np.all(before[:, 1] == 0.0)
    after = rows[rows[:, 0] >= 0.1025]
    expected = 1 - np.exp(-(after[:, 0] - 0.101) / lag.tau)
    np.testing.assert_allclose(after[:, 1], expected, rtol=1e-4)


@pytest.mark.parametrize("block_events", [True, False])
def test_the_outputs_the_checks_took_are_those_on_step_sees(block_events):
    """The recorder takes its row from ``Master.checked_outputs`` (the vector the finite check and the
    oscillation watch took): at every communication point, C rows and Python steps alike, it equals
    every component's outputs as they are when ``on_step`` runs; None before the first step."""
    system, pump = _system(4)
    m = MASTERS["hybrid"](system, 0.02, tolerance=1e-4, method="Rodas", block_events=block_events)
    seen = []

    def on_step(t):
        checked = None if m.checked_outputs is None else m.checked_outputs.copy()
        seen.append((checked, np.concatenate([c.y for c in system.components.values()])))

    m.run(0.3, on_step=on_step)
    assert seen[0][0] is None
    assert len(seen) == m.stats.steps + 1 and m.stats.steps > 50
    assert all(np.array_equal(checked, now) for checked, now in seen[1:])
    assert m.block_event_steps > 0 if block_events else m.block_event_steps == 0


@pytest.mark.parametrize("master", ["hybrid C rows", "hybrid Python", "gauss_seidel"])
def test_record_gets_every_communication_point_before_on_step_with_the_outputs_there(master):
    """``run(record=...)``, the run's recorder without a closure (cosim.masters.base): at t0 with
    None, then at every communication point (C rows, Python steps, a fixed-step master) with the
    vector the checks took, equal to every component's outputs taken independently, and always just
    before ``on_step`` at the same t."""
    system, pump = _system(4)
    if master == "gauss_seidel":
        m = MASTERS["gauss_seidel"](system, 0.005)
    else:
        m = MASTERS["hybrid"](system, 0.02, tolerance=1e-4, method="Rodas", block_events=master == "hybrid C rows")
    calls = []

    def record(t, outputs):
        now = np.concatenate([c.y for c in system.components.values()])
        calls.append(("record", t, None if outputs is None else outputs.copy(), now))

    m.run(0.3, on_step=lambda t: calls.append(("on_step", t)), record=record)
    assert len(calls) == 2 * (m.stats.steps + 1) and m.stats.steps > 50
    assert [c[0] for c in calls] == ["record", "on_step"] * (m.stats.steps + 1)
    assert all(r[1] == o[1] for r, o in zip(calls[::2], calls[1::2]))
    assert calls[0][2] is None and calls[-1][1] == pytest.approx(0.3, abs=1e-12)
    assert all(np.array_equal(c[2], c[3]) for c in calls[2::2])
    if master == "hybrid C rows":
        assert m.block_event_steps > 0



class Sink(DiscreteComponent):
    """Reads a block output once (its connection makes that output a watched coupling output)."""

    variables = (input("u", "1", 0.0, "read"), output("y", "1", 0.0, "last read"))

    def setup(self):
        self.sample_period = 10.0

    def sample(self, t_k, u):
        self.y[0] = u[0]


def test_the_oscillation_watch_stops_inside_a_c_interval_at_the_row_the_python_loop_stops_at():
    """The watch made to stop at the first growing reversal of a coupling output (window 1, growth 0):
    the held lag's output (read by a sink outside the block, tau = 2 ms) reverses when its drive steps
    from +1 to -1 at 130 ms, while it still rises (15 tau after the step to +1; the schedule's outputs,
    piecewise constant with a master step between their jumps, do not reverse).  The C
    loop's rows are checked one by one, so both loops stop at the same master step with the same
    message, and in the C run that step is one of its rows, after the event outside the block."""
    from cosim.component import ComponentError
    results = []
    for block_events in (True, False):
        system, pump = _system(2)
        comps = dict(system.components, sink=Sink("sink"))
        comps["src"].times, comps["src"].values = np.array([0.0, 0.1, 0.13]), np.array([[4 * UL_MIN, 0.0],
                                                                                      [4 * UL_MIN, 1.0],
                                                                                      [4 * UL_MIN, -1.0]])
        system = System(comps, [Connection("src.a", "pump.q_command"), Connection("src.b", "lag.u"),
                                Connection("lag.y", "sink.u")])
        m = MASTERS["hybrid"](system, 0.02, tolerance=1e-4, method="Rodas", block_events=block_events)
        m._watch.window, m._watch.growth = 1, 0.0
        rows = []
        with pytest.raises(ComponentError) as err:
            m.run(0.35, on_step=lambda t: rows.append(np.r_[t, system.output_vector()]))
        results.append((str(err.value), m.stats.steps, np.array(rows), m.block_event_steps))
    (msg_c, steps_c, rows_c, in_c), (msg_py, steps_py, rows_py, _) = results
    assert msg_c.startswith("lag.y: numerical instability") and msg_c == msg_py
    assert steps_c == steps_py and len(rows_c) == steps_c      # stopped before recording the step it failed at
    np.testing.assert_array_equal(rows_c, rows_py)
    t_stop = float(msg_c.split("t = ")[1].split(" s")[0])
    assert 0.13 < t_stop < 0.1501 and in_c > 0 and rows_c[-1, 0] < t_stop

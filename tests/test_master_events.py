"""The framework around the hybrid master's event loop (issue 14, framework cost per event):
the next-event table, time events that reload the block only when something changed, the
output buffer behind the finite check, the oscillation watch and the recorder."""
import math

import numpy as np
import pytest

from cosim.component import ComponentError, ContinuousComponent, DiscreteComponent
from cosim.masters import MASTERS
from cosim.masters.base import OscillationWatch
from cosim.masters.block import ContinuousBlock
from cosim.results import Recorder
from cosim.system import Connection, System
from cosim.variables import input, output, parameter


class Ramp(ContinuousComponent):
    """dx/dt = u, y = x; reset to 0 at ``t_reset`` (a time event of the block)."""

    states = ("x",)
    variables = (parameter("t_reset", "s", 0.05, "reset instant", min=0.0, max=10.0), input("u", "V", 1.0, "rate"),
                 output("y", "V", 0.0, "state"))

    def setup(self):
        super().setup()
        self.asked = 0

    def derivatives(self, t, x, u):
        return np.array([u[0]])

    def outputs(self, t, x, u):
        return np.array([x[0]])

    def next_event_time(self, t):
        return self.p.t_reset if t < self.p.t_reset else None

    def time_event(self, t, x, u):
        if abs(t - self.p.t_reset) < 1e-12:
            x[0] = 0.0
        return x


class Scheduled(DiscreteComponent):
    """Samples at listed instants only; counts its samples and how often it is asked for its next event."""

    variables = (input("u", "V", 0.0, "input"), output("y", "V", 0.0, "last sample"))
    TIMES = (0.013, 0.0371, 0.05, 0.0888)

    def setup(self):
        self.sample_period = 0.0
        self.sampled, self.asked = [], 0

    def next_event_time(self, t):
        self.asked += 1
        later = [s for s in self.TIMES if s > t + 1e-12]
        return later[0] if later else None

    def _do_step(self, t, dt):
        for s in self.TIMES:
            if t - 1e-12 <= s < t + dt:
                self.sample(t + dt, self.u)

    def sample(self, t_k, u):
        self.sampled.append(t_k)
        self.y[0] = u[0]


class Every(DiscreteComponent):
    """A 1 ms sampler: the master steps at every millisecond."""

    variables = (input("u", "V", 0.0, "input"), output("y", "V", 0.0, "held"))

    def setup(self):
        self.sample_period = 1e-3

    def sample(self, t_k, u):
        self.y[0] = u[0]


def ramp_system():
    comps = {"ramp": Ramp("ramp"), "sched": Scheduled("sched"), "every": Every("every")}
    return System(comps, [Connection("ramp.y", "sched.u"), Connection("ramp.y", "every.u")])


def test_a_component_outside_the_block_is_asked_for_its_next_event_only_after_it_was_stepped():
    """100 master steps (the 1 ms sampler), 4 scheduled events: each stepped exactly at its
    instant, and asked about twice per own event (propose after the step, and once at the
    start), not at every master step."""
    system = ramp_system()
    m = MASTERS["hybrid"](system, 1e-2, tolerance=1e-8)
    m.run(0.1)
    sched = system.components["sched"]
    assert m.stats.steps >= 100
    assert np.allclose(sched.sampled, np.array(Scheduled.TIMES) + m.event_delta, atol=1e-12)
    assert m.stats.component_steps["sched"] == 1 + len(Scheduled.TIMES)   # the initial event and the four
    assert sched.asked <= 2 * (len(Scheduled.TIMES) + 2)


def test_a_block_time_event_resets_the_state_and_leaves_the_outputs_consistent():
    """y = t before the reset at 50 ms, t - 50 ms after it (u = 1): exact for the solver; the
    recorded output right after the event is the reset state, and the samplers saw it."""
    system = ramp_system()
    rec = Recorder(system, ["ramp.y", "every.y"])
    m = MASTERS["hybrid"](system, 1e-2, tolerance=1e-8)
    m.run(0.1, on_step=rec)
    a = rec.arrays()
    t, y = a["time"], a["ramp.y"]
    expected = np.where(t < 0.05 - 1e-12, t, t - 0.05)
    assert np.max(np.abs(y - expected)) < 1e-9
    k = int(np.argmin(np.abs(t - 0.05)))
    assert y[k] == pytest.approx(0.0, abs=1e-12)
    assert a["every.y"][k + 1] == pytest.approx(t[k + 1] - 0.05, abs=1e-9)


def test_time_events_reload_the_block_only_when_a_state_changed():
    system = ramp_system()
    ramp = system.components["ramp"]
    block = ContinuousBlock(system, ["ramp"])
    X = np.array([0.3])
    block.load(0.02, X)
    n = block.loads
    assert np.array_equal(block.apply_time_events(0.02, X, loaded=True), X)   # nothing due at 20 ms
    assert block.loads == n
    X_new = block.apply_time_events(0.05, X)                                   # the reset is due
    assert X_new[0] == 0.0 and ramp.y[0] == 0.0 and ramp.x[0] == 0.0           # reloaded: consistent
    assert block.loads == n + 2                                                # the load asked for, the reload


class Pair(DiscreteComponent):
    variables = (output("a", "V", 0.0, "first"), output("b", "V", 0.0, "second"))

    def setup(self):
        self.sample_period = 1.0

    def sample(self, t_k, u):
        pass


def test_the_output_vector_holds_every_output_where_output_index_says():
    comps = {"p": Pair("p"), "q": Pair("q")}
    system = System(comps, [])
    comps["p"].y[:] = [1.0, 2.0]
    comps["q"].y[:] = [3.0, 4.0]
    Y = system.output_vector()
    for name, var, value in (("p", "a", 1.0), ("p", "b", 2.0), ("q", "a", 3.0), ("q", "b", 4.0)):
        assert Y[system.output_index(name, var)] == value
    comps["q"].y = np.array([5.0, 6.0])      # a component may rebind y (set_state)
    assert system.output_vector()[system.output_index("q", "b")] == 6.0
    rec = Recorder(system, ["q.b", "p.a"])
    rec(0.0)
    assert list(rec.arrays()["q.b"]) == [6.0] and list(rec.arrays()["p.a"]) == [1.0]


@pytest.mark.filterwarnings("ignore:overflow encountered", "ignore:invalid value encountered")
def test_finite_check_passes_finite_outputs_whose_sum_overflows_and_names_an_infinite_one():
    comps = {"p": Pair("p"), "q": Pair("q")}
    system = System(comps, [])
    comps["p"].y[:] = [1e308, 1e308]
    comps["q"].y[:] = [1e308, 0.0]
    assert not math.isfinite(system.output_vector().sum())
    system.check_finite(1.0)
    comps["q"].y[1] = -np.inf
    with pytest.raises(ComponentError, match=r"q\.b: output is not finite"):
        system.check_finite(1.0)


class _Scripted:
    """A stand-in System whose coupling values follow a script."""

    def __init__(self, rows):
        self.coupling_refs = [("c", f"y{i}") for i in range(rows.shape[1])]
        self.rows, self.k = rows, 0

    def coupling_values(self):
        self.k += 1
        return self.rows[self.k - 1].copy()


def reference_counts(rows):
    """The flip counts by the sign rule (np.sign(d) == -np.sign(d_prev), d != 0, |d| > |d_prev|)."""
    diff, count, out = np.zeros(rows.shape[1]), np.zeros(rows.shape[1], int), []
    for a, b in zip(rows[:-1], rows[1:]):
        d = b - a
        flips = (np.sign(d) == -np.sign(diff)) & (d != 0) & (np.abs(d) > np.abs(diff))
        count = np.where(flips, count + 1, 0)
        diff = d
        out.append(count.copy())
    return out


def test_the_oscillation_watch_counts_flips_as_the_sign_rule_does():
    rng = np.random.default_rng(3)
    rows = rng.choice([-2.0, -1.0, 0.0, 0.0, 1.0, 3.0], size=(400, 6)).cumsum(axis=0)
    rows[50:60, 2] = np.nan
    rows[200:203, 1], rows[300, 3] = np.inf, -np.inf         # increments of inf, -inf and nan
    rows[310:314, 0] = [1e-300, -1e-300, 2e-300, -4e-300]   # products of increments underflow
    rows[100:140, 4] = 7.0 * (-1.5) ** np.arange(40)       # a growing period-2 oscillation, stopped in time
    watch = OscillationWatch(_Scripted(rows), window=10 ** 6)
    counts = []
    for k in range(len(rows)):
        watch.check(float(k))
        if k:
            counts.append(watch._count.copy())
    assert max(c.max() for c in counts) >= 30
    for got, want in zip(counts, reference_counts(rows)):
        assert np.array_equal(got, want)


class _ScriptedOutputs(_Scripted):
    """_Scripted with every output in one buffer (System.output_vector) and a finite check that
    counts its calls and raises (``strict``) or not."""

    def __init__(self, rows, strict=False):
        super().__init__(rows)
        self._Y = np.zeros(rows.shape[1])
        self._coupling_index = np.arange(rows.shape[1])
        self.strict, self.finite_checks = strict, 0

    def output_vector(self):
        self._Y[:] = self.coupling_values()
        return self._Y

    def check_finite(self, t, outputs):
        self.finite_checks += 1
        if self.strict and not np.all(np.isfinite(outputs)):
            raise ComponentError("c", f"output is not finite at t = {t:.6g} s")


def _watched_rows():
    rng = np.random.default_rng(3)
    rows = rng.choice([-2.0, -1.0, 0.0, 0.0, 1.0, 3.0], size=(400, 6)).cumsum(axis=0)
    rows[50:60, 2] = np.nan
    rows[200:203, 1], rows[300, 3] = np.inf, -np.inf
    rows[310:314, 0] = [1e-300, -1e-300, 2e-300, -4e-300]
    rows[100:140, 4] = 7.0 * (-1.5) ** np.arange(40)        # a growing period-2 oscillation
    rows[150:190, 5] = 1e300 * (-1.5) ** np.arange(40)      # increments that overflow
    rows[330:400, 1] = 1e-290 * (-1.2) ** np.arange(70)     # start amplitudes near underflow
    return rows


@pytest.mark.filterwarnings("ignore:overflow encountered", "ignore:invalid value encountered")
@pytest.mark.parametrize("window", [10 ** 6, 25, 3])
def test_the_compiled_event_checks_count_and_stop_as_the_python_watch(window):
    """The C checks (cosim.masters.event_checks) against the Python watch, row by row: the same
    flip counts, the same stop with the same message; the finite check is asked exactly on the
    rows that hold a NaN or an inf."""
    from cosim.masters.event_checks import EventChecks
    rows = _watched_rows()
    python = OscillationWatch(_Scripted(rows), window=window)
    system = _ScriptedOutputs(rows)
    compiled = EventChecks(system, OscillationWatch(system, window=window))
    assert compiled._fn is not None, "no C compiler: the compiled checks are not tested"
    compiled.reset()
    system.k = 0          # the script from its first row (EventChecks took the buffer by one call)
    stops = 0
    for k in range(len(rows)):
        want = got = None
        try:
            python.check(float(k))
        except ComponentError as exc:
            want = str(exc)
        try:
            compiled(float(k), system.output_vector())
        except ComponentError as exc:
            got = str(exc)
        assert got == want, k
        assert system.finite_checks == (~np.isfinite(rows[:k + 1]).all(axis=1)).sum()
        if want is not None:
            stops += 1
            python.reset()
            compiled.reset()
        assert np.array_equal(compiled._count, python._count), k
    assert stops >= (1 if window < 10 ** 6 else 0)
    with pytest.raises(ComponentError, match="not finite at t = 50"):
        system = _ScriptedOutputs(rows, strict=True)
        checks = EventChecks(system, OscillationWatch(system, window=window))
        system.k = 0
        for k in range(len(rows)):
            checks(float(k), system.output_vector())


def test_the_oscillation_watch_stops_a_growing_period_two_oscillation_and_not_a_decaying_one():
    n = np.arange(60)
    growing = np.c_[np.ones(60), (-1.4) ** n]
    with pytest.raises(ComponentError, match="oscillates with growing amplitude"):
        watch = OscillationWatch(_Scripted(growing))
        for k in n:
            watch.check(float(k))
    decaying = np.c_[np.ones(60), (-0.7) ** n]
    watch = OscillationWatch(_Scripted(decaying))
    for k in n:
        watch.check(float(k))


def test_the_indicator_sign_test_agrees_with_the_array_rule():
    from cosim.masters.hybrid import sign_changed
    values = [-2.0, -1e-300, -0.0, 0.0, 1e-300, 3.0, np.inf, -np.inf, np.nan]
    rng = np.random.default_rng(5)
    for _ in range(3000):
        z_a, z_b = rng.choice(values, 3), rng.choice(values, 3)
        want = bool(((z_a != 0) & (np.sign(z_b) != np.sign(z_a))).any())
        assert sign_changed(z_a.tolist(), z_b.tolist()) == want, (z_a, z_b)


class OffsetSampler(DiscreteComponent):
    """Samples at k T + h (``sample_offset``), recording (t_k, the input there)."""

    variables = (input("u", "V", 0.0, "input"), output("y", "V", 0.0, "last sample"))

    def setup(self):
        self.sample_period, self.sample_offset = 0.01, 0.003
        self.seen = []

    def sample(self, t_k, u):
        self.seen.append((t_k, float(u[0])))
        self.y[0] = u[0]


@pytest.mark.parametrize("steps", [[0.001], [0.0035, 0.0007, 0.011], [0.05]])
def test_a_sample_offset_moves_the_instants_and_the_inputs_at_any_macro_step(steps):
    """Instants k T + h at any macro step (inside a step, at its start, several in one step),
    the inputs extrapolated there (u = 2 t + 1 given as value and slope at each step's start),
    t_k = k T passed to ``sample``; next_event_time is the next k T + h."""
    c = OffsetSampler("s")
    assert c.next_event_time(0.0) == pytest.approx(0.003) and c.next_event_time(0.003) == pytest.approx(0.013)
    t, k = 0.0, 0
    while t < 0.1 - 1e-12:
        dt = min(steps[k % len(steps)], 0.1 - t)
        c.set_inputs({"u": 2 * t + 1}, {"u": 2.0})
        c.do_step(t, dt)
        t += dt
        k += 1
    tk = np.array([s[0] for s in c.seen])
    np.testing.assert_allclose(tk, 0.01 * np.arange(10), atol=1e-12)
    np.testing.assert_allclose([s[1] for s in c.seen], 2 * (tk + 0.003) + 1, rtol=1e-12)


class Mixer(DiscreteComponent):
    """Three inputs (two connected, one left as set), an output with direct feedthrough (y = a + 10 b + 100 c)."""

    variables = (input("a", "V", 0.0, "a"), input("b", "mV", 0.0, "b"), input("c", "V", 0.0, "c"),
                 output("y", "V", 0.0, "sum", depends_on=("a", "b", "c")))

    def setup(self):
        self.sample_period = 1e-3
        self.set_calls = 0

    def _update_outputs(self):
        self.y[0] = self.u[0] + 10.0 * self.u[1] + 100.0 * self.u[2]

    def sample(self, t_k, u):
        pass


class CountingMixer(Mixer):
    """A component with its own ``set_input_vector`` (as an FMU has)."""

    def set_input_vector(self, u, du=None):
        self.set_calls += 1
        super().set_input_vector(u, du)


@pytest.mark.parametrize("cls", [Mixer, CountingMixer])
def test_feeding_the_inputs_in_one_pass_equals_gathering_and_setting_them(cls):
    """``System.feed_inputs``: the inputs, input derivatives and feedthrough outputs that
    ``set_input_vector(gather_inputs(name))`` leaves (units converted, the unconnected input kept); a
    component with its own ``set_input_vector`` is called through it."""
    def build():
        comps = {"p": Pair("p"), "m": cls("m")}
        system = System(comps, [Connection("p.a", "m.a"), Connection("p.b", "m.b")])
        comps["p"].y[:] = [1.5, -0.25]
        comps["m"].u[2], comps["m"].du[:] = 7.0, [1.0, 2.0, 3.0]
        return system, comps["m"]

    ref_system, ref = build()
    ref.set_input_vector(ref_system.gather_inputs("m"))
    system, m = build()
    system.feed_inputs("m")
    assert np.array_equal(m.u, ref.u) and np.array_equal(m.du, ref.du) and np.array_equal(m.y, ref.y)
    assert m.u[1] == -250.0 and m.u[2] == 7.0 and not m.du.any()      # V -> mV; the unconnected input kept
    assert m.y[0] == 1.5 - 2500.0 + 700.0
    assert m.set_calls == (1 if cls is CountingMixer else 0)


class Extrapolating(DiscreteComponent):
    """Samples every 10 ms; records the inputs it is handed."""

    variables = (input("u", "V", 0.0, "input"), output("y", "V", 0.0, "last sample"))

    def setup(self):
        self.sample_period = 1e-2
        self.seen = []

    def sample(self, t_k, u):
        self.seen.append(u[0])


class OwnInputAt(Extrapolating):
    """Its own input extrapolation (quadratic), which the sample loop must call."""

    def input_at(self, s):
        return self.u + self.du * s + s * s


@pytest.mark.parametrize("cls", [Extrapolating, OwnInputAt])
def test_the_sample_loop_extrapolates_the_inputs_as_input_at_does(cls):
    """``DiscreteComponent._do_step`` hands each instant u + du s (the base ``input_at``) or a
    subclass's own ``input_at``: a 35 ms step from t = 3 ms with u = 2, du = 5 samples 10, 20 and 30 ms."""
    comp = cls("c")
    comp.set_input_vector(np.array([2.0]), np.array([5.0]))
    comp.do_step(3e-3, 35e-3)
    s = np.array([k * 1e-2 + 0.0 - 3e-3 for k in (1, 2, 3)])      # k T + offset - t, as the loop forms it
    expected = 2.0 + 5.0 * s + (s * s if cls is OwnInputAt else 0.0)
    assert np.array_equal(np.array(comp.seen), expected)


class MilliPair(DiscreteComponent):
    variables = (output("a", "mV", 0.0, "first"), output("b", "mV", 0.0, "second"))

    def setup(self):
        self.sample_period = 1.0

    def sample(self, t_k, u):
        pass


class HeldRamp(Ramp):
    def held_inputs(self):
        return {"u": 1e-3}


def test_the_blocks_outside_inputs_are_the_sources_outputs_in_the_inputs_units_or_the_latched_value():
    """``ContinuousBlock.outside_inputs``: Python floats, each the source's output times the unit factor
    (mV -> V) or, for a held input, the value latched at the last hold instant; a NaN source makes
    the list differ from itself (a discontinuity at every step, as ``np.array_equal`` has it)."""
    src, free, held = MilliPair("src"), Ramp("free"), HeldRamp("held")
    system = System({"src": src, "free": free, "held": held}, [Connection("src.a", "free.u"), Connection("src.b", "held.u")])
    block = ContinuousBlock(system, ["free", "held"])
    src.y[:] = [0.1 + 2.0 ** -40, 7.3]
    block.latch(0.0, every=True)
    src.y[:] = [123.456789, -5.0]          # the held input keeps 7.3 mV until its next hold instant
    got = block.outside_inputs()
    assert all(type(v) is float for v in got)
    assert sorted(got) == sorted([123.456789 * 1e-3, 7.3 * 1e-3])
    block.latch(1e-3)
    assert sorted(block.outside_inputs()) == sorted([123.456789 * 1e-3, -5.0 * 1e-3])
    src.y[0] = np.nan
    assert block.outside_inputs() != block.outside_inputs()

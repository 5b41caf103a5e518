"""Sample reads (cosim.masters.hybrid, module docstring): a component whose sample instants only
read its inputs (``reads_at_samples``, the camera's exposure midpoint) is stepped there by the hybrid
master from the solver's interpolant, without an event: the inputs it reads equal an exact solution
to the tolerance, the run has one master event less per sample, and the compiled event loop reads
the same bits as the Python loop."""
import math
from collections import deque

import casadi as ca
import numpy as np
import pytest

from components.camera.camera import Camera
from cosim.component import ContinuousComponent, DiscreteComponent
from cosim.examples.bouncing_ball import BouncingBall, impact_times
from cosim.masters import MASTERS
from cosim.system import Connection, System
from cosim.variables import input, output

A, W = 20e-6, 2 * math.pi * 3.0      # the orbit's amplitude [m] and angular frequency [rad/s]


class Orbit(ContinuousComponent):
    """A cell on a known trajectory: x' = v, v' = -W^2 x from (A, 0), so x = A cos(W t)."""

    states = ("x", "v")
    variables = (output("x", "m", A, "position"), output("v", "m/s", 0.0, "velocity"))

    def initial_state(self):
        return np.array([A, 0.0])

    def derivatives(self, t, x, u):
        return np.array([x[1], -W ** 2 * x[0]])

    def outputs(self, t, x, u):
        return np.array([x[0], x[1]])

    def state_nominal(self):
        return np.array([A, A * W])

    def casadi_form(self):
        t, x, u = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("u", 0)
        return ca.Function("orbit", [t, x, u], [ca.vertcat(x[1], -W ** 2 * x[0]), ca.vertcat(x[0], x[1])])


class RecordingCamera(Camera):
    """The camera, keeping the inputs each frame was sampled with: (t_k + t_exp / 2, u)."""

    def setup(self):
        super().setup()
        self.read = []

    def sample(self, t_k, u):
        self.read.append((t_k + self.exposure / 2, *u))
        return super().sample(t_k, u)


class DelayedSampler(DiscreteComponent):
    """Reads its inputs at k T + offset and outputs them from k T + latency on (a camera without
    images); ``seen`` keeps (instant, inputs)."""

    reads_at_samples = True
    sample_period, sample_offset, latency = 0.037, 0.011, 0.02
    variables = (input("a", "m", 0.0, "first input"), input("b", "m/s", 0.0, "second input"),
                 input("c", "1", 0.0, "third input"), output("a_seen", "m", 0.0, "a delivered"),
                 output("b_seen", "m/s", 0.0, "b delivered"), output("c_seen", "1", 0.0, "c delivered"))

    def setup(self):
        self.seen, self.queue = [], deque()

    def sample(self, t_k, u):
        self.seen.append((t_k + self.sample_offset, *u))
        self.queue.append((t_k + self.latency, u.copy()))

    def _do_step(self, t, dt):
        status = super()._do_step(t, dt)
        while self.queue and self.queue[0][0] <= t + dt + 1e-9 * self.sample_period:
            self.y[:] = self.queue.popleft()[1]
        return status

    def next_event_time(self, t):
        nxt = super().next_event_time(t)
        return min(nxt, self.queue[0][0]) if self.queue and self.queue[0][0] > t else nxt

    def output_event_time(self, t):
        T, L = self.sample_period, self.latency
        return max(math.floor((t - L) / T + 1e-9) + 1, 0) * T + L


def _orbit_run(duration=0.4, **options):
    cam = RecordingCamera("camera", camera="bench_60fps", fidelity="ideal", seed=3)
    system = System({"orbit": Orbit("orbit"), "camera": cam},
                    [Connection("orbit.x", "camera.x"), Connection("orbit.v", "camera.vx")])
    m = MASTERS["hybrid"](system, 1.0, **{"tolerance": 1e-6, "method": "Rodas", **options})
    delivered = []
    m.run(duration, on_step=lambda t: delivered.append((t, *cam.y)))
    return m, cam, np.array(cam.read), np.array(delivered)


CONFIGS = {"C event loop": {}, "Python loop": {"block_events": False}, "one C call per step": {"compiled_loop": False},
           "Python RODAS4": {"compiled": False}, "Radau": {"method": "Radau"}}


@pytest.mark.parametrize("config", list(CONFIGS))
def test_the_camera_reads_the_cell_at_its_exposure_midpoint_to_the_tolerance(config):
    """A cell on x = A cos(W t) (20 um, 3 Hz: 0.38 mm/s, within a 1 ms exposure it moves 0.38 um)
    imaged by the camera at every exposure midpoint t_k + t_exp / 2: the inputs read there equal
    A cos(W t) and -A W sin(W t) within 3 tol x their scale, with the C event loop, the Python
    loop, the step in Python and Radau's collocation polynomial; and no master event falls on a
    midpoint (the read is no event)."""
    m, cam, read, delivered = _orbit_run(**CONFIGS[config])
    assert m.sample_reads == len(read) == 24 and m.stats.extra["sample_reads"] == 24
    t_mid = np.arange(24) / 60 + cam.exposure / 2
    np.testing.assert_allclose(read[:, 0], t_mid, rtol=0, atol=1e-15)
    tol = m.tolerance
    assert np.max(np.abs(read[:, 1] - A * np.cos(W * t_mid))) < 3 * tol * A
    assert np.max(np.abs(read[:, 7] + A * W * np.sin(W * t_mid))) < 3 * tol * A * W
    assert np.min(np.abs(delivered[:, 0][:, None] - t_mid[None, :])) > 1e-4
    if config == "C event loop":
        assert m._plan is not None


def test_the_reads_take_one_master_event_less_per_frame_and_the_same_values():
    """Against the same run with the midpoints as events (``sample_reads=False``, as every other
    master and the hybrid master before): as many master steps fewer as frames, the same sample
    instants, inputs equal to the tolerance, and the delivered measurements (ideal mode: the truth
    plus the calibrated noise, the same draws) equal to round-off times the tolerance."""
    m, cam, read, delivered = _orbit_run()
    m_ev, cam_ev, read_ev, delivered_ev = _orbit_run(sample_reads=False)
    assert m_ev.sample_reads == 0 and m.sample_reads == 24
    assert m_ev.stats.steps - m.stats.steps == 24
    np.testing.assert_array_equal(read[:, 0], read_ev[:, 0])
    assert np.max(np.abs(read[:, 1] - read_ev[:, 1])) < 3 * m.tolerance * A
    at_delivery = {round(r[0] * 1e9): r[1:] for r in delivered_ev}
    common = [r for r in delivered if round(r[0] * 1e9) in at_delivery]
    assert len(common) == len(delivered)      # every event of the run with reads is one of the other's
    assert max(np.max(np.abs(r[1:] - at_delivery[round(r[0] * 1e9)])) for r in common) < 3 * m.tolerance * A


def _ball_run(**options):
    ball, reader = BouncingBall("ball"), DelayedSampler("reader")
    system = System({"ball": ball, "reader": reader}, [Connection("ball.h", "reader.a"), Connection("ball.v", "reader.b")])
    m = MASTERS["hybrid"](system, 0.5, **{"tolerance": 1e-6, "method": "Rodas", **options})
    m.run(3.5)
    return m, np.array(reader.seen), np.array(ball.impacts)


def _ball_exact(t, impacts, g=9.81, e=0.8):
    """The ball's height and velocity at t from its exact impact times (cosim.examples.bouncing_ball)."""
    k = np.searchsorted(impacts, t)
    if k == 0:
        return 1.0 - 0.5 * g * t ** 2, -g * t
    s, v0 = t - impacts[k - 1], e ** k * g * impacts[0]
    return v0 * s - 0.5 * g * s ** 2, v0 - g * s


@pytest.mark.parametrize("config", ["C event loop", "Python loop", "one C call per step"])
def test_a_read_in_a_step_with_a_bounce_comes_from_before_or_after_the_bounce(config):
    """A bouncing ball read every 37 ms: a read instant inside the solver step in which the ball hits
    the floor is taken from that step's interpolant only before the located impact, and from the
    restarted solver after it (the pre-impact interpolant continues the parabola below the floor,
    tens of mm off).  Between impacts the height is a parabola, which the cubic Hermite interpolates
    exactly: the reads equal the exact motion within 1e-9 m."""
    m, seen, impacts = _ball_run(**CONFIGS[config])
    exact_impacts = impact_times(len(impacts))
    assert len(impacts) >= 5 and np.max(np.abs(impacts - exact_impacts)) < 1e-9
    assert len(seen) == m.sample_reads == int(3.5 / 0.037 - 0.011 / 0.037) + 1
    exact = np.array([_ball_exact(t, exact_impacts) for t in seen[:, 0]])
    assert np.max(np.abs(seen[:, 1] - exact[:, 0])) < 1e-9
    assert np.max(np.abs(seen[:, 2] - exact[:, 1])) < 1e-8
    near = np.min(np.abs(seen[:, 0][:, None] - impacts[None, :]), axis=1)
    assert np.sum(near < 0.02) >= 2         # reads close to impacts, in the steps that hold them


def test_the_compiled_event_loop_reads_the_bits_of_the_python_loop():
    """The orbit and a held lag driven by latched commands (restarts, latches, block events in C)
    read by the delayed sampler: the C event loop (``rodas_events``' reads) and the Python loop
    read the same instants and the same bits, and record the same rows."""
    from test_compiled_events import HeldLag, Schedule
    rows, seens = [], []
    for block_events in (True, False):
        src, reader = Schedule("src"), DelayedSampler("reader")
        rng = np.random.default_rng(4)
        src.times = np.sort(np.r_[0.0, rng.uniform(0, 0.5, 15)])
        src.values = np.c_[np.zeros(len(src.times)), rng.normal(0, 1, len(src.times))]
        system = System({"src": src, "orbit": Orbit("orbit"), "lag": HeldLag("lag"), "reader": reader},
                        [Connection("src.b", "lag.u"), Connection("lag.y", "reader.c"), Connection("orbit.x", "reader.a"),
                         Connection("orbit.v", "reader.b")])
        m = MASTERS["hybrid"](system, 0.02, tolerance=1e-5, method="Rodas", block_events=block_events)
        out = []
        m.run(0.5, on_step=lambda t: out.append(np.r_[t, system.output_vector()]))
        assert (m._plan is not None) == block_events
        if block_events:
            assert m.block_event_steps > 0.3 * m.stats.steps
        rows.append(np.array(out))
        seens.append(np.array(reader.seen))
    assert len(seens[0]) == 14
    np.testing.assert_array_equal(seens[0], seens[1])
    np.testing.assert_array_equal(rows[0], rows[1])


def test_the_camera_schedules_keep_their_answer_until_the_camera_is_stepped():
    """The contract ``HybridMaster._events`` and its event table rely on (``Component.next_event_time``):
    from any t' between the instant t it was asked at and its answer t_e, a schedule gives t_e again
    until the component is stepped.  Checked for the camera's events (midpoints and deliveries) and
    its deliveries alone (``output_event_time``), at every master step of a run, at 50 random t' each."""
    cam = RecordingCamera("camera", camera="bench_60fps", fidelity="ideal", seed=3)
    system = System({"orbit": Orbit("orbit"), "camera": cam}, [Connection("orbit.x", "camera.x")])
    m = MASTERS["hybrid"](system, 1.0, tolerance=1e-6, method="Rodas")
    rng = np.random.default_rng(0)
    checked = []

    def check(t):
        for schedule in (cam.next_event_time, cam.output_event_time):
            start = max(cam.t, t)
            te = schedule(start)
            assert te > start
            for s in rng.uniform(start, te, 50):
                assert schedule(s) == te
            checked.append(te)
    m.run(0.3, on_step=check)
    assert len(checked) == 2 * (m.stats.steps + 1)
    deliveries = np.unique([t for t in checked if abs(t * 60 - round(t * 60)) < 1e-9])
    assert len(deliveries) >= 18


@pytest.mark.parametrize("options", [{"co_simulate": ("orbit",)}, {"method": "CVODES"}])
def test_without_an_interpolant_of_the_inputs_the_midpoints_stay_events(options):
    """With the orbit co-simulated (stepped at communication points, a rollback could redo a read)
    or with CVODES (one call per interval, no per-step interpolant) there is nothing to read the
    inputs from: the camera's midpoints are master events as in the other masters, at the same
    instants, and the inputs there are the orbit's to the tolerance."""
    m, cam, read, _ = _orbit_run(duration=0.2, **options)
    assert m._readers == [] and m.sample_reads == 0 and len(read) == 12
    t_mid = read[:, 0]
    np.testing.assert_allclose(t_mid, np.arange(12) / 60 + cam.exposure / 2, rtol=0, atol=1e-15)
    assert np.max(np.abs(read[:, 1] - A * np.cos(W * t_mid))) < 10 * m.tolerance * A


def test_a_reader_fed_by_discrete_components_alone_is_stepped_at_its_instants():
    """No continuous states (no solver step to read from): the reader's instants stay master
    events, and it reads the held set points of the schedule there."""
    from test_compiled_events import Schedule
    src, reader = Schedule("src"), DelayedSampler("reader")
    src.times, src.values = np.array([0.0, 0.05, 0.1]), np.array([[0.0, 1.0], [0.0, 2.0], [0.0, 3.0]])
    m = MASTERS["hybrid"](System({"src": src, "reader": reader}, [Connection("src.b", "reader.c")]), 1.0,
                          tolerance=1e-6, method="Rodas")
    m.run(0.2)
    seen = np.array(reader.seen)
    assert m._readers == [] and len(seen) == 6
    np.testing.assert_allclose(seen[:, 0], 0.011 + 0.037 * np.arange(6), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(seen[:, 3], [1.0, 1.0, 2.0, 3.0, 3.0, 3.0])

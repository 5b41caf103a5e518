"""The adaptive master's error control keeps its promise (issue 14, item 3).

Three mechanisms, each isolated on a system with an exact solution, then the stiff
fluidic-valve bench against a converged monolithic solve:

* outputs at rest start from 0: the declared ``nominal`` gives the scale (before, the
  relative control on ~0 signals stopped the bench at t = 1e-7 s);
* a step-mean output (a pump's delivered flow) is controlled through its integral over the
  step, not as a point value (one step and two half steps of a ramp differ by slope h / 4 in
  the "mean over the last step", ratio ~10 at every h before);
* a command step at a time event is straddled by the event step, so the one step H and the
  two steps H/2 see it at the same instant (before, the step ending at the event took the
  new value and the error ratio was O(1) at every H).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from components.fluidics.pumps import SyringePump
from components.signals import VoltageProfile
from cosim.component import ContinuousComponent
from cosim.masters import MASTERS
from cosim.masters.gauss_seidel import step_mean_first
from cosim.system import Connection, System
from cosim.variables import input, output, parameter

Q_MAX = 1e-9 / 60        # 1 uL/min in m^3/s
T_RAMP = 0.05


def ramp_volume(t):
    """Exact volume of the profile 0 -> Q_MAX ramped over T_RAMP, then held."""
    t = np.asarray(t, float)
    return np.where(t < T_RAMP, Q_MAX * t ** 2 / (2 * T_RAMP), Q_MAX * (t - T_RAMP / 2))


def test_a_step_mean_output_is_controlled_through_its_integral():
    pump = SyringePump("pump", mode="profile", fidelity="mean", reproducibility=0.0,
                       profile=[{"t": "0 s", "q": "0 m^3/s"}, {"t": f"{T_RAMP} s", "q": f"{Q_MAX} m^3/s", "ramp": True}])
    system = System({"pump": pump}, [])
    tol = 1e-3
    m = MASTERS["adaptive"](system, 1e-3, 0, tolerance=tol, control="global")
    trace = []
    m.run(0.07, on_step=lambda t: trace.append((t, pump.get_output("volume"))))
    t, v = np.array(trace).T
    assert t[-1] == pytest.approx(0.07)
    assert np.max(np.abs(v - ramp_volume(t))) <= 3 * tol * ramp_volume(0.07)
    assert m.stats.rejected_steps <= 2


class Lag(ContinuousComponent):
    """tau dy/dt = u - y: a first-order lag driven by a command."""

    states = ("y",)
    variables = (parameter("tau", "s", 2e-3, "time constant", min=1e-9, max=1e3),
                 input("u", "V", 0.0, "command"), output("y", "V", 0.0, "lagged command", nominal=1e-3))

    def derivatives(self, t, x, u):
        return np.array([(u[0] - x[0]) / self.p.tau])

    def outputs(self, t, x, u):
        return np.array([x[0]])


@pytest.mark.parametrize("base", ["gauss_seidel", "jacobi"])
def test_a_command_step_at_a_time_event_meets_the_tolerance(base):
    """A 10 mV step at 20 ms into a 2 ms lag: y = 10 mV (1 - exp(-(t - 20 ms) / tau))."""
    cmd = VoltageProfile("cmd", profile=[{"t": "0 s", "v": "0 V"}, {"t": "20 ms", "v": "10 mV"}])
    lag = Lag("lag")
    system = System({"cmd": cmd, "lag": lag}, [Connection("cmd.command", "lag.u")])
    tol = 1e-3
    m = MASTERS["adaptive"](system, 1e-3, 0, tolerance=tol, control="global", base=base)
    trace = []
    m.run(0.04, on_step=lambda t: trace.append((t, lag.get_output("y"))))
    t, y = np.array(trace).T
    exact = np.where(t > 0.02, 0.01 * (1 - np.exp(-(t - 0.02) / 2e-3)), 0.0)
    assert t[-1] == pytest.approx(0.04)
    assert np.max(np.abs(y - exact)) <= 3 * tol * 0.01


def test_the_source_of_a_step_mean_output_steps_before_its_consumer_in_a_loop():
    """bench_fluidic_valve: the valves' swept flows (step means) feed the chip, the chip's
    pressures feed the valves; the adaptive master's Gauss-Seidel base steps the valves first."""
    from cosim.scenario import build_system, read_scenario
    spec, _ = read_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "bench_fluidic_valve.yaml", [])
    system, _, _ = build_system(spec)
    order = step_mean_first(system)
    assert system.order.index("chip") < system.order.index("valve_left")
    assert order.index("valve_left") < order.index("chip") and order.index("valve_right") < order.index("chip")
    assert sorted(order) == sorted(system.order)


def _fluidic_error(tol: float, duration: str) -> tuple[float, dict]:
    from components.studies.benchmarks import FLUIDIC_SIGNALS, SCEN, errors, master_override, run
    base = [f"duration={duration}", "outputs=[%s]" % ", ".join(FLUIDIC_SIGNALS), "summary={}"]
    _, ref, err, _ = run(SCEN / "bench_fluidic_valve.yaml", base + ["master={type: monolithic, step: 1 ms, rtol: 1e-10}"])
    assert err is None, err
    _, arr, err, out = run(SCEN / "bench_fluidic_valve.yaml", base + [master_override("adaptive", tol, None)])
    assert err is None, err
    return max(errors(arr, ref, FLUIDIC_SIGNALS).values()), out.stats


@pytest.mark.slow
@pytest.mark.parametrize("tol", [1e-2, 1e-3])
def test_adaptive_master_meets_its_tolerance_on_the_fluidic_valve_bench(tol):
    """Pumps + chip + two valves over the first 50 ms (pump ramp, the left valve's 8 mV step
    at 20 ms): max relative error over the bench signals <= 3 tol against the monolithic
    Radau at rtol 1e-10 (the same error norm as ``cosim bench``).  ~1-3 min each."""
    error, stats = _fluidic_error(tol, "0.05 s")
    assert math.isfinite(error) and error <= 3 * tol, (error, stats)


def test_the_step_count_is_bounded():
    from cosim.component import ComponentError
    from test_masters import oscillator
    m = MASTERS["adaptive"](oscillator(), 1e-3, 1, tolerance=1e-6, control="global", max_steps=20)
    with pytest.raises(ComponentError, match="max_steps = 20"):
        m.run(1.0)
    assert m.stats.steps + m.stats.rejected_steps == 20

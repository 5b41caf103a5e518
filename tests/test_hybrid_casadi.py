"""The CasADi forms (chip, valve, pump) are the numpy continuous forms, to round-off, and the
compiled block gives the hybrid master the same answer as the component-by-component path."""
from pathlib import Path

import numpy as np
import pytest

from cosim.run import prepare, run_scenario
from cosim.scenario import read_scenario

SCEN = Path(__file__).resolve().parents[1] / "scenarios"


def _prepared(scenario):
    spec, _ = read_scenario(SCEN / f"{scenario}.yaml", ["components.camera.parameters.fidelity=ideal",
                                                        "master={type: hybrid, step: 5 ms, tolerance: 1e-3}"])
    system, _refs, _pruned, master = prepare(spec)
    master.initialize(0.0)
    return system, master


@pytest.fixture(scope="module")
def device():
    return _prepared("hold_and_ramp")


def _random_point(name, comp, rng):
    """A state and input far from the operating point: open to shut gaps, both flow signs, contact."""
    x = np.asarray(comp.x, float) * (1 + 0.3 * rng.standard_normal(len(comp.x))) \
        + 10 * np.asarray(comp.state_nominal()) * rng.standard_normal(len(comp.x))
    u = comp.u.copy()
    if name == "chip":
        u[0:2] = rng.uniform(0, 3e-11, 2)
        u[2:4] = rng.uniform(1e-7, 2e-4, 2)      # includes gaps below the 1 um leak gap
        u[4:6] = rng.normal(0, 1e-11, 2)
    elif name.startswith("valve"):
        u[0], u[1] = rng.uniform(-0.2, 1.0), rng.normal(0, 50)
        x[1] = rng.uniform(-1e-4, 2.1e-4)         # beyond the contact at 198 um
    else:
        u[0] = rng.normal(0, 2e-11)
    return x, u


@pytest.mark.parametrize("scenario, name", [("hold_and_ramp", "chip"), ("hold_and_ramp", "valve_left"),
                                             ("hold_and_ramp", "pump_main"),
                                             ("hold_and_ramp_current_drive", "valve_left")])   # preloaded spring
def test_casadi_form_is_the_numpy_form_to_round_off(device, scenario, name):
    system, _ = device if scenario == "hold_and_ramp" else _prepared(scenario)
    comp = system.components[name]
    f = comp.casadi_form()
    rng = np.random.default_rng(1)
    for _ in range(100):
        x, u = _random_point(name, comp, rng)
        dx, y = (np.asarray(v).ravel() for v in f(0.0, x, u))
        dx_np, y_np = comp.derivatives(0.0, x, u), comp.outputs(0.0, x, u)
        # relative per entry, entries that cancel to ~0 against the vector's own scale
        assert np.all(np.abs(dx - dx_np) <= 1e-11 * np.maximum(np.abs(dx_np), 1e-9 * np.max(np.abs(dx_np)))), name
        assert np.all(np.abs(y - y_np) <= 1e-11 * np.maximum(np.abs(y_np), 1e-30)), name


def test_the_casadi_chip_takes_its_default_gaps_and_zero_flows_for_unconnected_inputs(device):
    """An unconnected input is NaN: the numpy chip uses gap_*_default and zero source flow.
    The CasADi form must too (a symbolic ``v != v`` is simplified away to 0, which gave a
    hybrid run with unconnected gaps 1e-4 of the outflow)."""
    system, _ = device
    comp = system.components["chip"]
    f = comp.casadi_form()
    x = np.asarray(comp.x, float)
    u = comp.u.copy()
    u[0:2] = 1e-11, 2e-12
    u[2:6] = np.nan
    dx, y = (np.asarray(v).ravel() for v in f(0.0, x, u))
    assert np.all(np.isfinite(dx)) and np.all(np.isfinite(y))
    np.testing.assert_allclose(dx, comp.derivatives(0.0, x, u), rtol=1e-11, atol=1e-30)
    np.testing.assert_allclose(y, comp.outputs(0.0, x, u), rtol=1e-11, atol=1e-30)


def test_compiled_jacobian_matches_central_differences(device):
    """The exact (algorithmic) dF/dX against central differences of the block's F, and F
    against the component-by-component numpy path.  (The numpy path's forward-difference
    input step, sqrt(eps) 1e-6 at u = 0, is too small for a 0 Pa chamber pressure: its
    dv/dp is 33 % off there, so it is not the reference.)"""
    _system, master = device
    block = master.block
    assert master.compiled
    X = block.stack()
    block.load(0.0, X)
    J, F = block.jacobian(0.0, X), block.rhs(0.0, X)
    compiled, block.compiled = block.compiled, None
    try:
        F_np = block.rhs(0.0, X)
    finally:
        block.compiled = compiled
        block.load(0.0, X)
    assert np.allclose(F, F_np, rtol=1e-10, atol=1e-12 * np.max(np.abs(F_np)))
    J_cd = np.zeros_like(J)
    for j in range(len(X)):
        h = 1e-6 * max(abs(X[j]), master._scale[j])
        Xp, Xm = X.copy(), X.copy()
        Xp[j] += h
        Xm[j] -= h
        J_cd[:, j] = (block.rhs(0.0, Xp) - block.rhs(0.0, Xm)) / (2 * h)
    big = np.abs(J_cd) > 1e-8 * np.max(np.abs(J_cd))
    assert np.max(np.abs(J - J_cd)[big] / np.abs(J_cd)[big]) < 1e-5


def test_compiled_time_derivative_matches_central_differences():
    """dF/dt (exact, for the Rosenbrock step) against central differences in t of the block's F
    on bench_fluidic_valve, inside the main pump's 50 ms flow ramp (F depends on t there) and
    after it (dF/dt = 0)."""
    spec, _ = read_scenario(SCEN / "bench_fluidic_valve.yaml", ["master={type: hybrid, step: 1 ms, tolerance: 1e-3}"])
    _system, _refs, _pruned, master = prepare(spec)
    master.initialize(0.0)
    block = master.block
    assert master.compiled
    X = block.stack()
    block.load(0.0, X)
    for t, moving in ((0.01, True), (0.03, True), (0.07, False)):
        Ft = block.compiled.time_derivative(t, X)
        h = 1e-7
        Ft_cd = (block.rhs(t + h, X) - block.rhs(t - h, X)) / (2 * h)
        big = np.abs(Ft_cd) > 1e-6 * np.max(np.abs(Ft_cd))
        assert big.any() == moving, t
        assert np.allclose(Ft[big], Ft_cd[big], rtol=1e-4), (t, np.max(np.abs(Ft - Ft_cd)[big] / np.abs(Ft_cd)[big]))
        if not moving:
            assert not Ft.any()


def test_compiled_block_gives_the_same_run_as_the_numpy_path():
    """bench_fluidic_valve (pumps, chip, two valves, one driven shut), 40 ms at tolerance 1e-5:
    compiled and numpy block agree to the tolerance on every fluidic signal."""
    from components.studies.benchmarks import FLUIDIC_SIGNALS, errors

    def run(opt):
        spec, raw = read_scenario(SCEN / "bench_fluidic_valve.yaml",
                                  ["duration=40 ms", "master={type: hybrid, step: 1 ms, tolerance: 1e-5, %s}" % opt])
        out = run_scenario(spec, raw, progress=False, plots=False)
        assert out.complete, out.error
        return out
    fast, slow = run("compiled: true"), run("compiled: false")
    assert fast.stats["compiled"] and not slow.stats["compiled"]
    assert max(errors(fast.arrays, slow.arrays, FLUIDIC_SIGNALS).values()) < 1e-5


def test_numpy_fd_jacobian_matches_the_exact_one_at_a_zero_chamber_pressure(device):
    """The numpy path's forward differences (one component at a time) against the compiled
    exact dF/dX at t = 0, where the valves' chamber pressure input is 0 Pa: its step comes from
    the input's declared nominal (1 Pa), not from 1e-6 x |u| (a 1.5e-14 Pa step, 33 % off)."""
    _system, master = device
    block = master.block
    X = block.stack()
    block.load(0.0, X)
    assert any(c.u[1] == 0.0 for c in block.comps if c.name.startswith("valve"))
    J = block.jacobian(0.0, X)
    compiled, block.compiled = block.compiled, None
    try:
        J_fd = block.jacobian(0.0, X, master._scale)
    finally:
        block.compiled = compiled
        block.load(0.0, X)
    big = np.abs(J) > 1e-8 * np.max(np.abs(J))
    assert np.max(np.abs(J_fd - J)[big] / np.abs(J)[big]) < 1e-4


def test_a_load_hands_each_component_its_states_apart_from_the_callers_array_and_after_a_rollback():
    """``CompiledBlock.load`` / ``load_states`` with the kernel bound (cosim.masters.block_casadi):
    every component's x (plain arrays and the cell's ``x`` properties alike) and t are those of the
    loaded X; a later change of the caller's X does not reach them (they are the block's own
    buffer, not views of X), the next load replaces them, and after a rollback's ``set_state`` (which
    replaces x, y and u by the snapshot's arrays) a load binds them to the block's buffers again."""
    spec, _ = read_scenario(SCEN / "hold_and_ramp.yaml", ["components.camera.parameters.fidelity=ideal"])
    _system, _refs, _pruned, master = prepare(spec)      # the main job's master: RODAS4 and G in C
    master.initialize(0.0)
    block, compiled = master.block, master.block.compiled
    assert compiled is not None and compiled._kernel is not None
    rng = np.random.default_rng(3)
    X1 = block.stack()
    X2 = X1 + master._scale * rng.uniform(0.5, 1.0, len(X1))

    def states():
        return np.concatenate([np.asarray(c.x, float) for c in block.comps])

    arg = X2.copy()
    block.load(0.25, arg, outside=False)
    arg[:] = 0.0
    np.testing.assert_array_equal(states(), X2)
    assert all(c.t == 0.25 for c in block.comps)
    compiled.load_states(0.5, X1)
    np.testing.assert_array_equal(states(), X1)
    assert all(c.t == 0.5 for c in block.comps)
    pump, sl = block.comps[0], block.slices[0]
    block.load(1.0, X1, outside=False)
    y1 = pump.y.copy()
    block.load(1.0, X2, outside=False)
    snapshot = pump.get_state()           # at X2
    assert not np.array_equal(pump.y, y1)
    block.load(1.0, X1, outside=False)
    pump.set_state(snapshot)              # x, y and u: the snapshot's own arrays, X2's values
    np.testing.assert_array_equal(pump.x, X2[sl])
    block.load(1.0, X1, outside=False)    # bound to the block's buffers again
    np.testing.assert_array_equal(pump.x, X1[sl])
    np.testing.assert_array_equal(pump.y, y1)
    np.testing.assert_array_equal(states(), X1)

"""Masters on the two-mass oscillator, whose exact solution is a matrix exponential."""
import numpy as np
import pytest
from scipy.linalg import expm

from cosim.examples.oscillator import MassOne, MassTwo, exact_solution
from cosim.masters import MASTERS
from cosim.system import Connection, System

T_END = 1.0


def oscillator():
    return System({"m1": MassOne("m1"), "m2": MassTwo("m2")},
                  [Connection("m2.F_c", "m1.F_c"), Connection("m1.x1", "m2.x1"), Connection("m1.v1", "m2.v1")])


def final_error(master, h, extrapolation, **opts):
    system = oscillator()
    m = MASTERS[master](system, h, extrapolation, **opts)
    m.run(T_END)
    X = np.r_[system.components["m1"].x, system.components["m2"].x]
    return np.max(np.abs(X - exact_solution(T_END)[0])), m


@pytest.mark.parametrize("master", ["jacobi", "gauss_seidel", "multirate"])
@pytest.mark.parametrize("extrapolation, order", [(0, 1), (1, 2)])
def test_coupling_error_shrinks_at_the_expected_order(master, extrapolation, order):
    steps = [4e-3, 2e-3, 1e-3]
    errors = [final_error(master, h, extrapolation)[0] for h in steps]
    observed = np.log2(errors[0] / errors[1]), np.log2(errors[1] / errors[2])
    assert errors[2] < errors[0]
    assert min(observed) == pytest.approx(order, abs=0.25), observed


def test_multirate_with_a_slow_component_converges_at_first_order():
    errors = [final_error("multirate", h, 0, rates={"m2": 2})[0] for h in (2e-3, 1e-3, 5e-4)]
    observed = np.log2(errors[1] / errors[2])
    assert observed == pytest.approx(1.0, abs=0.25)


def test_monolithic_reference_is_exact_to_its_tolerance():
    err, _ = final_error("monolithic", 1e-2, 0, rtol=1e-10, atol=1e-12)
    assert err < 1e-7


def test_adaptive_master_meets_its_local_tolerance():
    """Each accepted step's true local error (exact flow from the same state) is within tolerance."""
    tol = 1e-5
    system = oscillator()
    m1, m2 = system.components["m1"], system.components["m2"]
    p1, p2 = m1.p, m2.p
    A = np.array([[0, 1, 0, 0],
                  [-(p1.k1 + p2.kc) / p1.m1, -(p1.d1 + p2.dc) / p1.m1, p2.kc / p1.m1, p2.dc / p1.m1],
                  [0, 0, 0, 1],
                  [p2.kc / p2.m2, p2.dc / p2.m2, -(p2.k2 + p2.kc) / p2.m2, -(p2.d2 + p2.dc) / p2.m2]])
    master = MASTERS["adaptive"](system, 1e-3, 1, tolerance=tol)
    trace = []
    master.run(T_END, on_step=lambda t: trace.append((t, np.r_[m1.x, m2.x])))
    ratios = []
    for (t0, x0), (t1, x1) in zip(trace[:-1], trace[1:]):
        local = x1 - expm(A * (t1 - t0)) @ x0
        ratios.append(abs(local[0]) / (tol * 1.0))  # x1's nominal magnitude is its amplitude, 1 m
    assert max(ratios) < 3.0, max(ratios)


def test_adaptive_master_needs_fewer_steps_than_fixed_step_for_the_same_error():
    err_adaptive, m = final_error("adaptive", 1e-3, 1, tolerance=1e-5)
    steps = m.stats.steps
    err_fixed, _ = final_error("jacobi", T_END / steps, 1)
    assert err_adaptive < err_fixed


def test_adaptive_master_stops_naming_the_component_when_it_cannot_meet_the_tolerance():
    from cosim.component import ComponentError
    system = oscillator()
    master = MASTERS["adaptive"](system, 1e-2, 0, tolerance=1e-14, min_step=1e-4)
    with pytest.raises(ComponentError, match=r"m[12]\.\w+: adaptive master cannot meet tolerance"):
        master.run(T_END)


def test_rollback_restores_the_state_bit_for_bit():
    system = oscillator()
    master = MASTERS["gauss_seidel"](system, 1e-3, 1)
    master.initialize()
    for k in range(10):
        master.advance(k * 1e-3, 1e-3)
    snapshot = master.get_state()
    before = {n: (c.x.copy(), c.y.copy(), c.u.copy()) for n, c in system.components.items()}
    for k in range(10, 30):
        master.advance(k * 1e-3, 1e-3)
    master.set_state(snapshot)
    for n, c in system.components.items():
        for a, b in zip(before[n], (c.x, c.y, c.u)):
            assert np.array_equal(a, b)
    # and the continuation after rollback repeats itself exactly
    master.advance(10e-3, 1e-3)
    first = system.components["m1"].x.copy()
    master.set_state(snapshot)
    master.advance(10e-3, 1e-3)
    assert np.array_equal(first, system.components["m1"].x)


def test_energy_of_the_undamped_oscillator_is_conserved_by_the_monolithic_reference():
    system = oscillator()
    m = MASTERS["monolithic"](system, 1e-2, 0, rtol=1e-10, atol=1e-13)
    m.run(T_END)
    c1, c2 = system.components["m1"], system.components["m2"]
    (x1, v1), (x2, v2) = c1.x, c2.x
    p1, p2 = c1.p, c2.p
    energy = 0.5 * (p1.m1 * v1 ** 2 + p2.m2 * v2 ** 2 + p1.k1 * x1 ** 2 + p2.k2 * x2 ** 2 + p2.kc * (x2 - x1) ** 2)
    assert energy == pytest.approx(0.5 * (p1.k1 + p2.kc) * 1.0 ** 2, rel=1e-7)


@pytest.mark.parametrize("tol", [1e-2, 1e-3, pytest.param(1e-4, marks=pytest.mark.slow),
                                 pytest.param(1e-5, marks=pytest.mark.slow), pytest.param(1e-6, marks=pytest.mark.slow)])
def test_adaptive_master_with_global_control_meets_the_tolerance_on_every_state(tol):
    """Global error of every state (x2 is an unconnected output: a chain end) <= 3 tol,
    relative to each state's amplitude, and not wasted: >= 0.1 tol (measured 0.51-0.52 at
    1e-2 .. 1e-6); the local control misses by x20 and more.  1e-4 .. 1e-6: 10-80 s."""
    system = oscillator()
    m = MASTERS["adaptive"](system, 1e-3, 1, tolerance=tol, control="global")
    trace = []
    m.run(T_END, on_step=lambda t: trace.append((t, np.r_[system.components["m1"].x, system.components["m2"].x])))
    t = np.array([r[0] for r in trace])
    X = np.array([r[1] for r in trace])
    exact = exact_solution(t)
    ratio = np.max(np.abs(X - exact) / np.max(np.abs(exact), axis=0)) / tol
    assert 0.1 <= ratio <= 3.0, ratio
    local = MASTERS["adaptive"](oscillator(), 1e-3, 1, tolerance=tol, control="local")
    local.run(T_END)
    assert local.stats.steps < m.stats.steps

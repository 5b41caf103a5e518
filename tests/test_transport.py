"""CellTransport: saddle growth rate, time of flight, large-step stability, extrapolation."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from components.fluidics.transport import CellTransport, GONE, OUTLET, SADDLE, TRANSIT
from cosim.component import ParameterError

W = 500e-6
Q = 15e-9 / 60  # 15 uL/min per arm: U = 1 mm/s in the 500 um chip (thesis 4.2)


def run(c, t_end, dt, t=0.0):
    out = []
    while t < t_end - 1e-12:
        h = min(dt, t_end - t)
        assert c.do_step(t, h) == 0
        t += h
        out.append((t, *c.y))
    return np.array(out)


def test_saddle_growth_rate_equals_strain_rate():
    e, xs, ys = 7.0, 20e-6, -10e-6
    c = CellTransport(width=W, settling_velocity=0.0)   # on the mid-plane, where e is the chip's
    c.set_inputs(dict(strain_rate=e, x_stagnation=xs, y_stagnation=ys, q_arm_top=Q))
    c.place(xs + 1e-7, ys + 100e-6, phase=SADDLE)
    r = run(c, 1.2, 0.013)
    assert np.all(r[:, 6] == SADDLE)
    slope_x = np.polyfit(r[:, 0], np.log(r[:, 1] - xs), 1)[0]
    slope_y = np.polyfit(r[:, 0], np.log(r[:, 2] - ys), 1)[0]
    assert slope_x == pytest.approx(e, rel=1e-9)
    assert slope_y == pytest.approx(-e, rel=1e-9)
    # velocity outputs are the extensional field
    assert c.get_output("vx") == pytest.approx(e * (c.get_output("x") - xs))


def test_time_of_flight_uniform_arm_analytic():
    # g = 1: tof = (L_T - W) / (U f), f = 2.0962 on the axis of a square duct (Bruus 2008)
    c = CellTransport(width=W, entrance_profile=False)
    c.set_inputs(dict(strain_rate=1e4, q_arm_top=Q, release=1.0))
    run(c, 2.0, 0.01)
    U = Q / W**2
    assert c.get_output("time_of_flight") == pytest.approx((3e-3 - W) / (2.0962 * U), rel=2e-4)


def test_time_of_flight_off_midplane_is_longer_and_matches_integral():
    z0 = 0.3 * W
    c = CellTransport(width=W, z0=z0, x0=0.1 * W, settling_velocity=0.0)
    e = 3.396 * (Q / W**2) / W
    c.set_inputs(dict(strain_rate=e, q_arm_top=Q, release=1.0))
    run(c, 3.0, 0.05)
    V = c.arm_speed(Q, 0.1 * W, z0)
    # independent quadrature of dt = dy / (V g(y)) with scipy's ODE solver
    sol = solve_ivp(lambda t, y: [-V * float(c.g(y[0]))], (0, 10), [3e-3],
                    events=lambda t, y: y[0] - W, rtol=1e-10, atol=1e-12)
    assert c.get_output("time_of_flight") == pytest.approx(sol.t_events[0][0], rel=1e-3)
    c0 = CellTransport(width=W, settling_velocity=0.0)
    c0.set_inputs(dict(strain_rate=e, q_arm_top=Q, release=1.0))
    run(c0, 3.0, 0.05)
    assert c.get_output("time_of_flight") > c0.get_output("time_of_flight")


@pytest.mark.parametrize("dt", [1e-6, 1e-3, 0.1, 1.0])
def test_any_macro_step_gives_the_same_trajectory(dt):
    e = 3.396 * (Q / W**2) / W
    ref = CellTransport(width=W, x0=3e-6, settling_velocity=0.0)   # arm and saddle: exact at any dt
    c = CellTransport(width=W, x0=3e-6, settling_velocity=0.0)
    for k in (ref, c):
        k.set_inputs(dict(strain_rate=e, x_stagnation=1e-6, y_stagnation=-2e-6, q_arm_top=Q, release=1.0))
    t_end = 2.0 if dt >= 1e-3 else 1e-3
    run(ref, t_end, 1e-3 if dt >= 1e-3 else 1e-4)
    run(c, t_end, dt)
    for name, tol in (("x", 1e-9), ("y", 1e-9)):
        assert c.get_output(name) == pytest.approx(ref.get_output(name), abs=tol, rel=1e-6)
    assert c.get_output("phase") == ref.get_output("phase")


def test_stability_at_large_dt_and_large_strain():
    c = CellTransport(width=W, x0=1e-6)
    c.set_inputs(dict(strain_rate=500.0, q_arm_top=Q, release=1.0))
    r = run(c, 20.0, 1.0)
    assert np.all(np.isfinite(r[:, :8]))
    assert r[-1, 6] == GONE and abs(r[-1, 1]) == pytest.approx(6e-3)
    # a cell exactly on the stagnation streamline stays there (unstable equilibrium)
    c = CellTransport(width=W, x0=0.0)
    c.set_inputs(dict(strain_rate=500.0, q_arm_top=Q, release=1.0))
    run(c, 20.0, 1.0)
    assert c.get_output("x") == 0.0 and c.get_output("phase") == SADDLE
    assert abs(c.get_output("y")) < 1e-12


def test_extrapolated_inputs_against_fine_ode():
    # moving stagnation point and ramping strain rate: exponential midpoint substeps
    e0, de, xs0, dxs = 3.0, 2.0, 0.0, 20e-6
    c = CellTransport(width=W, settling_velocity=0.0)   # on the mid-plane, where e is the chip's
    c.place(2e-6, 50e-6, phase=SADDLE)
    t, dt = 0.0, 0.25
    while t < 1.0 - 1e-12:
        u = dict(strain_rate=e0 + de * t, x_stagnation=xs0 + dxs * t, y_stagnation=0.0, q_arm_top=Q)
        c.set_inputs(u, dict(strain_rate=de, x_stagnation=dxs))
        c.do_step(t, dt)
        t += dt
    f = lambda t, z: [(e0 + de * t) * (z[0] - xs0 - dxs * t), -(e0 + de * t) * z[1]]
    sol = solve_ivp(f, (0, 1.0), [2e-6, 50e-6], rtol=1e-11, atol=1e-15)
    assert c.get_output("phase") == SADDLE
    assert c.get_output("x") == pytest.approx(sol.y[0, -1], rel=1e-7)
    assert c.get_output("y") == pytest.approx(sol.y[1, -1], rel=1e-7)


def test_phases_release_and_rollback():
    e = 3.396 * (Q / W**2) / W
    c = CellTransport(width=W, x0=2e-6)
    c.set_inputs(dict(strain_rate=e, q_arm_top=Q))
    run(c, 0.5, 0.1)
    assert c.get_output("phase") == 0 and c.get_output("y") == pytest.approx(3e-3)
    c.set_inputs(dict(release=1.0))
    run(c, 0.6, 0.1, t=0.5)
    assert c.get_output("phase") == TRANSIT and c.get_output("vy") < 0
    snap = c.get_state()
    y1 = run(c, 3.0, 0.1, t=0.6)[-1]
    c.set_state(snap)
    y2 = run(c, 3.0, 0.1, t=0.6)[-1]
    assert np.array_equal(y1, y2)
    assert y1[6] in (SADDLE, OUTLET, GONE)


def test_settling_is_clamped_at_the_wall():
    c = CellTransport(width=W, settling_velocity=50e-6, cell_radius=5e-6)
    c.set_inputs(dict(strain_rate=1.0, q_arm_top=Q, release=1.0))
    run(c, 0.5, 0.1)
    assert c.get_output("z") == pytest.approx(-25e-6)
    run(c, 10.0, 1.0, t=0.5)
    assert c.get_output("z") == pytest.approx(-(0.5 * W - 5e-6))


def test_a_fibroblast_sediments_at_the_stokes_speed_and_leaves_the_focal_plane_within_a_second():
    """Default: v = 2 a^2 drho g / (9 eta) = 3.27 um/s (a = 5 um, drho = 60 kg/m^3, water), so
    1.25 um (half the 2.5 um depth of field) takes < 1 s and the floor of a W = 100 um channel
    (45 um) ~14 s; a 10 mPa s buffer settles 10x slower."""
    v = 2 * 25e-12 * 60 * 9.81 / (9 * 1e-3)
    W = 100e-6
    c = CellTransport(width=W)
    c.set_inputs(dict(strain_rate=1.0, q_arm_top=Q, release=1.0))
    run(c, 0.5, 0.1)
    assert c.get_output("z") == pytest.approx(-0.5 * v, rel=1e-9)
    assert 1.25e-6 / v < 1.0 and 10 < (0.5 * W - 5e-6) / v < 25
    slow = CellTransport(width=W, eta=1e-2)
    slow.set_inputs(dict(strain_rate=1.0, q_arm_top=Q, release=1.0))
    run(slow, 0.5, 0.1)
    assert slow.get_output("z") == pytest.approx(-0.05 * v, rel=1e-9)


def test_invalid_parameters():
    with pytest.raises(ParameterError):
        CellTransport(width=W, x0=W)
    with pytest.raises(ParameterError):
        CellTransport(width=W, junction_distance=2 * W)


def test_the_arm_to_centre_handover_is_continuous_with_the_stagnation_point_below_the_centre():
    """With ys = -12.7 um the forced switch point ys + W/4 lies below the arm's tau table
    (from 0.2 W): the cell used to jump 20.2 -> 12.3 um in one 3 ms step (seen in a 15 fps
    run).  No step may move it further than (arm speed + saddle speed) x dt."""
    e, ys, dt, W = 8.2, -12.7e-6, 3e-3, 100e-6
    tr = CellTransport("transport", width=W, junction_distance=1.5e-3, settling_velocity=0.0)
    tr.place(0.0, 40e-6, phase=TRANSIT, t=0.0)
    q = 0.1 * e * W ** 3                   # a slow arm: the switch is forced at ys + W/4
    tr.set_inputs(dict(strain_rate=e, x_stagnation=0.0, y_stagnation=ys, q_arm_top=q, release=0.0))
    V = tr.arm_speed(q, 0.0, 0.0)
    t, y = 0.0, tr.get_output("y")
    for _ in range(1000):
        tr.do_step(t, dt)
        t += dt
        y_new = tr.get_output("y")
        assert abs(y_new - y) <= 1.01 * dt * (V + e * abs(y - ys)), (y, y_new)
        y = y_new
    assert abs(y - ys) < 1e-6                # and it still reaches the stagnation point

"""How the compiled block is written, not what it computes: the duct series by recurrences
(components.fluidics.transport.duct_ratio_sx, components.fluidics.chip_equations.rect_duct_resistance),
CasADi's common-subexpression elimination, J and F_t with their sparsity and W factored in J's
block triangular form (cosim.masters.compiled_rodas) give the same F, J and RODAS4 step as the
direct sums, the dense J and the dense LU, to round-off."""
import math

import casadi as ca
import numpy as np
import pytest

from components.fluidics import chip_equations, hydraulics as hy, transport
from components.fluidics.crossslot_flow import _duct_velocity_ratio
from components.valve import valve_equations
from cosim.masters.block_casadi import compose
from cosim.masters.compiled_rodas import CompiledRodas, block_triangular, kernel_for
from cosim.masters.rodas import Rodas
from cosim.run import prepare
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN


@pytest.fixture(autouse=True)
def cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("COSIM_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cosim_cache"))


def direct_duct_ratio_sx(s, z, width, depth, nterms):
    """Bruus eq. 4.47 term by term, one exp pair and one sin per term (the form before the recurrences)."""
    h, w = depth, width
    n = np.arange(1, 2 * nterms, 2, dtype=float)
    q = h ** 3 * w / 12.0 * (1.0 - np.sum(192.0 * h / (np.pi ** 5 * n ** 5 * w) * np.tanh(n * np.pi * w / (2 * h))))
    total = 0.0
    for nk in n:
        a, b = nk * np.pi / h * ca.fabs(s), nk * np.pi * w / (2 * h)
        ratio = ca.exp(a - b) * (1 + ca.exp(-2 * a)) / (1 + np.exp(-2 * b))
        total = total + (1.0 - ratio) * ca.sin(nk * np.pi / h * (z + h / 2.0)) / nk ** 3
    return total * float(4 * h ** 2 / np.pi ** 3 / (q / (w * h)))


def direct_rect_duct_resistance(mu, length, width, height):
    """Eq. 4.10 with one exp per term (the form before the recurrence)."""
    W, H = ca.fmax(width, height), ca.fmin(width, height)
    aspect = H / W
    rem = 0.0
    for n in range(1, 31, 2):
        e = ca.exp(-n * math.pi / aspect)
        rem = rem + 2.0 * e / (1.0 + e) / n ** 5
    return 12.0 * mu * length / (W * H ** 3) / (1.0 - aspect * 192.0 / math.pi ** 5 * (hy._LAMBDA5 - rem))


def test_duct_series_by_recurrence_is_the_term_by_term_sum():
    """Values against the numpy series (crossslot_flow, exp and sin per term) and the gradient
    against the term-by-term CasADi sum, at random points of the 100 um duct within a cell radius
    of the walls (where the transport clamps), to 1e-13 / 1e-11 relative."""
    W = H = 100e-6
    s, z = ca.SX.sym("s"), ca.SX.sym("z")
    new, old = (ca.Function("f", [s, z], [f, ca.gradient(f, ca.vertcat(s, z))])
                for f in (transport.duct_ratio_sx(s, z, W, H, 60), direct_duct_ratio_sx(s, z, W, H, 60)))
    rng = np.random.default_rng(4)
    for a, b in rng.uniform(-45e-6, 45e-6, (300, 2)):
        v, g = (np.asarray(x, float).ravel() for x in new(a, b))
        v_old, g_old = (np.asarray(x, float).ravel() for x in old(a, b))
        ref = float(_duct_velocity_ratio(a, b, W, H, 60))
        assert abs(v[0] - ref) <= 1e-13 * abs(ref)
        assert abs(v[0] - v_old[0]) <= 1e-13 * abs(ref)
        scale = np.max(np.abs(g_old))
        assert np.all(np.abs(g - g_old) <= 1e-11 * np.maximum(np.abs(g_old), 1e-3 * scale)), (a, b, g, g_old)


def test_rect_duct_series_by_recurrence_is_eq_4_10():
    """The valve land's resistance (eq. 4.10) from 0.1 um to 1 mm gaps, either side the longer,
    against hydraulics.rect_duct_resistance (numpy tanh series) and its derivative against the
    term-by-term CasADi form, to 1e-14 / 1e-12 relative."""
    g = ca.SX.sym("g")
    for width in (500e-6, 1e-7):
        new, old = (ca.Function("R", [g], [R, ca.jacobian(R, g)])
                    for R in (chip_equations.rect_duct_resistance(1e-3, 2.5e-3, width, g),
                              direct_rect_duct_resistance(1e-3, 2.5e-3, width, g)))
        for gap in np.geomspace(1e-7, 1e-3, 200):
            R, dR = (float(x) for x in new(gap))
            R_old, dR_old = (float(x) for x in old(gap))
            assert abs(R - hy.rect_duct_resistance(1e-3, 2.5e-3, width, gap)) <= 1e-14 * R
            assert abs(dR - dR_old) <= 1e-12 * abs(dR_old), (width, gap)


def two_series_transport_form(tr):
    """The transport's dx/dt and outputs as written before one arm speed served both arms: the
    top arm's V f(x, z) g(y) and the outlet's V f(y, z) g(x) sign(x), both evaluated."""
    t, X, u, d = tr._symbols()
    px, py, pz = X[0], X[1], X[2]
    e, xs, ys, q = u[0], u[1], u[2], u[3]
    phase, tof, resting = d[0], d[1], d[2]
    k = tr._sx_strain_factor(pz)
    v_arm = tr._sx_arm_speed(q, px, pz) * tr._sx_g(py)
    v_out = tr._sx_arm_speed(q, py, pz) * tr._sx_g(px) * ca.sign(px)
    is_ = lambda ph: phase == ph  # noqa: E731
    moving = ca.logic_or(ca.logic_or(is_(transport.TRANSIT), is_(transport.SADDLE)), is_(transport.OUTLET))
    dx = ca.if_else(is_(transport.SADDLE), k * e * (px - xs), ca.if_else(is_(transport.OUTLET), v_out, 0.0))
    dy = ca.if_else(is_(transport.SADDLE), -k * e * (py - ys), ca.if_else(is_(transport.TRANSIT), -v_arm, 0.0))
    dz = ca.if_else(ca.logic_and(moving, resting == 0), -tr.v_settle, 0.0)
    vx = ca.if_else(is_(transport.SADDLE), e * (px - xs), ca.if_else(is_(transport.OUTLET), v_out, 0.0))
    vy = ca.if_else(is_(transport.SADDLE), -e * (py - ys), ca.if_else(is_(transport.TRANSIT), -v_arm, 0.0))
    y = ca.vertcat(px, py, pz, vx, vy, phase, ca.if_else(is_(transport.SADDLE), 1.0, 0.0), tof)
    dX = ca.vertcat(dx, dy, dz)
    return ca.Function("old", [t, X, u, d], [dX, y, ca.jacobian(dX, ca.vertcat(X, u))])


@pytest.fixture(scope="module")
def main_job():
    spec, _ = read_scenario(SCEN / "hold_and_ramp.yaml", ["duration=0.1 s", "components.camera.parameters.fidelity=ideal"])
    _system, _refs, _pruned, master = prepare(spec)
    master.initialize(0.0)
    return master


def test_transport_form_is_the_two_series_form_in_every_phase(main_job):
    """The cell transport's form with one arm speed for the phase's arm against both arm speeds
    evaluated (the form before): dx/dt, the outputs and d(dx/dt)/d(x, u) bit for bit in the
    waiting, transit, saddle and outlet phases, the cell anywhere in the cross and its arms."""
    tr = main_job.block.comps[main_job.block.names.index("transport")]
    t, X, u, d = tr._symbols()
    dX, y = tr.casadi_form()(t, X, u, d)
    new = ca.Function("new", [t, X, u, d], [dX, y, ca.jacobian(dX, ca.vertcat(X, u))])
    old = two_series_transport_form(tr)
    rng = np.random.default_rng(3)
    for trial in range(200):
        x = np.r_[rng.uniform(-3e-3, 3e-3, 2), rng.uniform(-50e-6, 50e-6)]
        uu = np.r_[rng.uniform(0, 60), rng.normal(0, 5e-6, 2), rng.uniform(0, 3e-11), 1.0]
        dd = np.r_[(transport.WAITING, transport.TRANSIT, transport.SADDLE, transport.OUTLET)[trial % 4], -1.0, 0.0]
        for a, b in zip(new(0.0, x, uu, dd), old(0.0, x, uu, dd)):
            assert np.array_equal(np.asarray(ca.densify(a)), np.asarray(ca.densify(b))), trial


def chain(n_blocks_seed):
    """A linear ODE dX/dt = A X whose A has a block triangular form of several blocks (a 3 x 3
    and two 2 x 2 strongly connected parts, single states, couplings one way), in a random order."""
    rng = np.random.default_rng(n_blocks_seed)
    sizes = [2, 1, 3, 1, 2, 1]
    n = sum(sizes)
    A = np.zeros((n, n))
    start = 0
    for m in sizes:
        blk = rng.normal(0, 30, (m, m)) - 40 * np.eye(m)
        A[start:start + m, start:start + m] = blk
        if start:
            A[start:start + m, rng.integers(0, start, 2)] = rng.normal(0, 20, (m, 2))   # fed by earlier parts
        start += m
    order = rng.permutation(n)
    return A[np.ix_(order, order)]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_block_triangular_step_is_the_dense_step(seed):
    """The compiled step with J's sparsity (W factored block by block) against the same kernel with
    the dense J (one block: the dense LU of W) and against the Python step (LAPACK): 20 steps, the
    times and states to 1e-8 relative (round-off that the error estimate, a small difference of
    stages, carries into the step sizes: the bound of test_rodas_compiled); the structure found
    has several blocks."""
    A = chain(seed)
    n = len(A)
    t, X, P = ca.SX.sym("t"), ca.SX.sym("X", n), ca.SX.sym("P", 1)
    dX = ca.mtimes(ca.DM(A), X) + P[0] * ca.sin(20 * t) * ca.DM(np.eye(n)[:, 0])
    F = ca.Function("block_F", [t, X, P], [dX])
    sparse = (ca.Function("block_J", [t, X, P], [ca.jacobian(dX, X)]), ca.Function("block_Ft", [t, X, P], [ca.jacobian(dX, t)]))
    dense = (ca.Function("block_J", [t, X, P], [ca.densify(ca.jacobian(dX, X))]),
             ca.Function("block_Ft", [t, X, P], [ca.densify(ca.jacobian(dX, t))]))
    assert block_triangular(sparse[0].sparsity_out(0))["nb"] >= 5
    assert block_triangular(dense[0].sparsity_out(0))["nb"] == 1
    p, X0 = np.array([0.7]), np.random.default_rng(seed).normal(0, 1, n)
    fun = lambda t, y: np.asarray(F(t, y, p)).ravel()  # noqa: E731
    runs = [CompiledRodas(kernel_for(F, *js), fun, 0.0, X0, 1.0, p, rtol=1e-6, atol=1e-9, first_step=1e-3)
            for js in (sparse, dense)]
    runs.append(Rodas(fun, 0.0, X0, 1.0, lambda t, y: np.asarray(dense[0](t, y, p)), rtol=1e-6, atol=1e-9,
                      first_step=1e-3, time_derivative=lambda t, y: np.asarray(dense[1](t, y, p)).ravel()))
    for _ in range(20):
        for r in runs:
            r.step()
        ref = runs[1]
        for r in (runs[0], runs[2]):
            assert abs(r.t - ref.t) <= 1e-8 * ref.t
            assert np.all(np.abs(r.y - ref.y) <= 1e-8 * np.max(np.abs(ref.y)))


@pytest.mark.slow
def test_main_job_block_F_J_and_step_are_the_direct_forms(main_job, monkeypatch):
    """The main job's 45-state block as compiled now (recurrences, cse, sparse J, block triangular
    LU) against the block composed from the term-by-term series without cse, with the dense J and
    the dense LU: F, J and one compiled RODAS4 step (h = 0.2 ms, or the step the control takes)
    at random states around the operating point, the transport in each of its moving phases."""
    block = main_job.block
    new = block.compiled
    monkeypatch.setattr(transport, "duct_ratio_sx", direct_duct_ratio_sx)
    monkeypatch.setattr(chip_equations, "rect_duct_resistance", direct_rect_duct_resistance)
    monkeypatch.setattr(valve_equations, "rect_duct_resistance", direct_rect_duct_resistance)
    monkeypatch.setattr(ca, "cse", lambda e: e)
    old = compose(block)
    t, X, P = ca.SX.sym("t"), ca.SX.sym("X", block.n), ca.SX.sym("P", new._p.size)
    dX = old.F(t, X, P)
    J_dense = ca.Function("block_J", [t, X, P], [ca.densify(ca.jacobian(dX, X))])
    Ft_dense = ca.Function("block_Ft", [t, X, P], [ca.densify(ca.jacobian(dX, t))])
    monkeypatch.undo()
    k_new, k_old = kernel_for(new.F, new.J, new.Ft), kernel_for(old.F, J_dense, Ft_dense)
    assert block_triangular(new.J.sparsity_out(0))["nb"] > 10
    X0, P0 = block.stack(), new._p.copy()
    phase = len(new.outside) + 0          # the transport's phase, first of its discrete states in P
    rng = np.random.default_rng(7)
    nominal = np.concatenate([np.asarray(c.state_nominal(), float) for c in block.comps])
    for trial in range(12):
        x = X0 * (1 + 0.2 * rng.standard_normal(block.n)) + nominal * rng.standard_normal(block.n)
        x[39:41] = rng.uniform(-30e-6, 30e-6, 2)        # the cell's x, y within the cross
        p = P0 * (1 + 0.2 * rng.standard_normal(P0.size))
        p[phase:] = P0[phase:]
        p[phase] = (transport.TRANSIT, transport.SADDLE, transport.OUTLET)[trial % 3]
        F_new, F_old = (np.asarray(f(0.1, x, p), float).ravel() for f in (new.F, old.F))
        assert np.all(np.abs(F_new - F_old) <= 1e-12 * np.maximum(np.abs(F_old), 1e-6 * np.abs(F_old).max()))
        J_new, J_old = np.asarray(ca.densify(new.J(0.1, x, p)), float), np.asarray(J_dense(0.1, x, p), float)
        assert np.all(np.abs(J_new - J_old) <= 1e-11 * np.maximum(np.abs(J_old), 1e-9 * np.abs(J_old).max()))
        steps = []
        for k in (k_new, k_old):
            y, f0, atol = x.copy(), F_old.copy(), 1e-3 * nominal
            y_new, f_new, io = np.zeros(block.n), np.zeros(block.n), np.zeros(16)
            io[:5] = 0.1, 1.1, 2e-4, 0.0, 1e-3
            assert k.fn(*(a.ctypes.data for a in (p, y, f0, atol, y_new, f_new, io))) == 0
            steps.append((io[5], y_new))
        (h_new, y_a), (h_old, y_b) = steps
        assert abs(h_new - h_old) <= 1e-8 * h_old        # after rejections: the bound of test_rodas_compiled
        off = np.abs(y_a - y_b) / (atol + 1e-3 * np.abs(y_b))     # in units of the error the step controls
        assert off.max() <= 1e-6, (trial, int(off.argmax()), off.max())

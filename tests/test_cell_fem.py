"""Full FSI cell model (components/cell/fsi.py): analytic slope, mesh convergence, area
conservation, relaxation time, reduced vs full, the FullCell component."""
import math
import time

import numpy as np
import pytest

from components.cell.fsi import CellFSI, FullCell, Geometry
from cosim.component import Component, Status
from cosim.variables import output, parameter
from test_cell_reduced import rigid_cylinder_traction


def box(n, L=30.0, scale=8):
    return CellFSI(n, Geometry("box", L=L, h_far=2.5 * scale / n if n > scale else 2.5))


def test_meshes_do_not_depend_on_earlier_meshes_in_the_session():
    """gmsh options survive gmsh.clear(): the fluid mesh's MeshSizeFromPoints = 0 once
    reached the next solid mesh (n_arc 8: 10 triangles instead of 64), so a test passed
    alone and failed after other FSI tests.  The solid mesh must have its nominal size
    h = (pi/2) / n_arc (independent: the element count of a uniform mesh of the quarter disk,
    area pi/4, triangles ~ sqrt(3)/4 h^2) whatever was meshed before, and the cross-slot
    mesh must not change after a cell's fluid mesh."""
    from components.cell.fsi import fluid_mesh, solid_mesh
    from components.fluidics.crossslot_flow import build_mesh
    n = 8
    h = 0.5 * math.pi / n
    cross_before = build_mesh(0.2, r_c=0.25)
    meshes = []
    for _ in range(2):
        fluid_mesh(None, Geometry("box", L=30.0, h_far=2.5), 0.2)
        meshes.append(solid_mesh(n)[0])
    m = meshes[1]
    edges = np.linalg.norm(m.p[:, m.facets[0]] - m.p[:, m.facets[1]], axis=0)
    assert edges.max() < 1.6 * h
    assert 0.5 < m.t.shape[1] / ((math.pi / 4) / (math.sqrt(3) / 4 * h ** 2)) < 2.0
    assert np.array_equal(meshes[0].t, meshes[1].t)
    cross_after = build_mesh(0.2, r_c=0.25)
    assert np.array_equal(cross_before.p, cross_after.p) and np.array_equal(cross_before.t, cross_after.t)


def test_a_failed_polish_round_is_rolled_back_and_keeps_the_last_converged_state():
    """CellFSI.polish re-solves on regenerated meshes; a round that raises (no convergence,
    as at n_arc 8, Ca 0.3) must not lose the converged point: the state, load and D of the
    last converged round come back, and the rounds before it are returned."""
    m = CellFSI(8, Geometry("box", L=30.0, h_far=2.5))
    m.steady(0.05, tol=1e-8, max_it=80)
    D_converged, U_converged, load = m.taylor_D(), m.state.U.copy(), m.load
    real_steady = m.steady

    def failing_steady(target, **kw):
        m.state.U[:] += 1e-3          # a half-done, diverging iterate left behind
        raise RuntimeError("steady FSI did not converge (test)")

    m.steady = failing_steady
    assert m.polish(0.05) == [D_converged]
    assert m.load == load and np.array_equal(m.state.U, U_converged)
    assert m.taylor_D() == D_converged
    m.steady = real_steady


def test_small_deformation_slope_against_independent_analysis():
    slope = rigid_cylinder_traction(0.0)[0] / 2.0      # independent: (4 eta E n) / (2 G) per Ca
    ca = 0.005
    s = {}
    for L in (30.0, 60.0):
        s[L] = box(8, L).steady(ca) / ca
    # finite box: the disturbance stress decays like (R/L)^2 -> Richardson in L
    s_inf = s[60.0] + (s[60.0] - s[30.0]) / 3.0
    assert s[30.0] == pytest.approx(slope, rel=1e-2)
    assert s_inf == pytest.approx(2.0, rel=2e-3)
    assert abs(s[60.0] - 2.0) < abs(s[30.0] - 2.0)


@pytest.mark.slow
def test_mesh_convergence_and_area_conservation():
    """Refinement of the cell and its neighbourhood (h ~ 1/n_arc at the interface, the
    far-field size 2.5 R fixed: the error that matters sits at the interface)."""
    ca = 0.1
    D, err_J = [], []
    for n in (8, 16, 32):
        m = box(n, scale=64)
        D.append(m.steady(ca, tol=1e-10))
        # global area: exact, because the constant is in the P1 pressure space
        assert m.area_ratio() == pytest.approx(1.0, abs=1e-10)
        err_J.append(m.incompressibility_error())
    d1, d2 = D[0] - D[1], D[1] - D[2]
    order = math.log(abs(d1 / d2), 2)
    assert order > 1.5, (D, order)
    assert abs(d2) / D[2] < 1e-3
    # local incompressibility det F = 1 converges with the mesh
    assert err_J[2] < err_J[1] < err_J[0]


def test_relaxation_time_matches_eta_over_G():
    """From the steady state at small Ca the flow stops: D relaxes with tau = eta / G.

    Backward Euler of a single mode gives D_{n+1}/D_n = 1 / (1 + dt/tau) exactly, so tau
    is read off without time-discretisation error."""
    m = box(8)
    D0 = m.steady(0.01)
    dt = 0.2
    D = [D0]
    for _ in range(3):
        D.append(m.step(0.0, dt))
    ratio = np.array(D[1:]) / np.array(D[:-1])
    tau = dt / (1 / ratio - 1)
    assert np.allclose(tau, 1.0, rtol=2e-2)     # box error ~0.5 % as in the slope


def test_fullcell_component_quasi_steady():
    c = FullCell("cell", cell_type="fibroblast_cancerous", eta=1e-2, n_arc=8)
    e = 0.01 * c.G / c.p.eta
    c.set_inputs({"strain_rate": e})
    c.do_step(0.0, 1e-3)
    D = c.get_output("D")
    assert D == pytest.approx(0.02, rel=1.5e-2)
    assert c.get_output("a") * c.get_output("b") == pytest.approx(c.R ** 2, rel=1e-12)
    assert c.get_output("angle") == 0.0


@pytest.mark.slow
def test_reduced_matches_full_in_calibrated_range():
    """Tolerance 1.5 % in D: the fit residual (< 0.5 %) plus the n_arc = 16 mesh and box errors."""
    import json
    from components.cell.reduced import CALIBRATION, steady_D
    cal = json.load(open(CALIBRATION))
    k = cal["coefficients"]
    m = box(16)
    for ca in (0.05, 0.15, min(0.25, cal["calibrated_range"]["Ca_max"])):
        Df = m.steady(ca)
        Dr = steady_D(ca, k["k1"], k["k2"])
        assert Dr == pytest.approx(Df, rel=1.5e-2), (ca, Dr, Df)


@pytest.mark.slow
def test_time_step_convergence_order():
    """Backward-Euler start-up D(t = 0.8 eta/G) at Ca = 0.01 for dt = 0.4, 0.2, 0.1: order ~1."""
    D = []
    for dt in (0.4, 0.2, 0.1):
        m = box(8)
        for _ in range(int(round(0.8 / dt))):
            d = m.step(0.01, dt)
        D.append(d)
    order = math.log(abs((D[0] - D[1]) / (D[1] - D[2])), 2)
    assert 0.8 < order < 1.3


@pytest.mark.slow
def test_benchmark_point_D02_mesh_converged():
    t0 = time.perf_counter()
    Ds = []
    for n in (8, 16):
        Ds.append(box(n, scale=8).steady(0.1, tol=1e-9))
    assert abs(Ds[0] - Ds[1]) / Ds[1] < 1e-2
    print(f"D(Ca=0.1) = {Ds[1]:.5f}, wall {time.perf_counter() - t0:.1f} s for n_arc 8 and 16")


class _StrainSource(Component):
    """A strain rate ramp e (1 + t / 1 ms) (test source)."""

    variables = (parameter("e", "1/s", 0.0, "strain rate at t = 0"), output("strain_rate", "1/s", 0.0, "e(t)"))

    def _do_step(self, t, dt):
        return Status.OK

    def _update_outputs(self):
        self.y[0] = self.p.e * (1.0 + self.t / 1e-3)


def test_failed_fullcell_step_is_discarded_and_the_master_retries():
    """A solve that raises inside do_step is rolled back and returned as DISCARD with the
    reason; the adaptive master retries a shorter step (here the second solve of the run,
    the first error-controlled step, fails once)."""
    from cosim.masters import MASTERS
    from cosim.system import Connection, System
    cell = FullCell("cell", cell_type="fibroblast_cancerous", eta=1e-2, n_arc=8)
    src = _StrainSource("src", e=0.01 * cell.G / cell.p.eta)
    calls = {"n": 0, "fail": 1}
    real = cell.model.continuation

    def flaky(*a, **k):
        calls["n"] += 1
        if calls["n"] == calls["fail"]:
            raise IndexError("mesh extraction failed (injected)")
        return real(*a, **k)

    cell.model.continuation = flaky
    U0 = cell.model.state.U.copy()
    cell.set_inputs({"strain_rate": src.p.e})
    assert cell.do_step(0.0, 1e-3) == Status.DISCARD
    assert "IndexError" in cell.discard_reason and cell.t == 0.0
    assert np.array_equal(cell.model.state.U, U0)          # rolled back
    calls.update(n=0, fail=2)
    system = System({"src": src, "cell": cell}, [Connection("src.strain_rate", "cell.strain_rate")])
    master = MASTERS["adaptive"](system, 1e-3, tolerance=1e-3)
    stats = master.run(2e-3)
    assert stats.rollbacks >= 1 and cell.n_discards == 2
    assert cell.ca_last > 0.015 and cell.get_output("D") == pytest.approx(2 * cell.ca_last, rel=1.5e-2)


@pytest.mark.slow
def test_fsi_curve_passes_D_06_monotone_with_area_conserved():
    """Adaptive continuation (rejected steps halved, secant predictor) with the pseudo-time
    solid sub-problem (pseudo_dt), each point from D ~ 0.7 on re-solved on regenerated fluid
    meshes (polish), carries the steady FSI to Ca 0.4, D ~ 0.77 (the thesis's Sepran model
    broke at 0.58); D rises monotonically and the cell area is exact (the constant is in
    the P1 pressure space).  The path of scenarios/results/fsi.md (without the polishing
    the same path stalls at Ca 0.385 on n_arc 8)."""
    m = box(8)
    D = []
    for ca in (0.1, 0.3, 0.35, 0.4):
        D.append(m.continuation(ca, pseudo_dt=1.0, max_it=80))
        if ca >= 0.35:
            D[-1] = m.polish(ca, pseudo_dt=1.0, max_it=80)[-1]
    assert m.area_ratio() == pytest.approx(1.0, abs=1e-10)
    assert np.all(np.diff(D) > 0) and D[1] > 0.58 and D[-1] > 0.75, D
    assert np.all(np.diff([d for _, d in m.history]) > 0)


def test_fsi_scenario_completes_a_short_run():
    """scenarios/hold_and_ramp_fsi.yaml (the main job with the full FSI cell at the camera
    rate), shortened: it completes, the full cell was solved at the frame rate, and the full
    and reduced cells agree on D at every frame where the full one was re-solved."""
    from pathlib import Path
    from cosim.run import run_scenario
    from cosim.scenario import read_scenario
    path = Path(__file__).resolve().parents[1] / "scenarios" / "hold_and_ramp_fsi.yaml"
    spec, raw = read_scenario(path, ["duration=0.4 s", "components.camera.parameters.fidelity=ideal"])
    out = run_scenario(spec, raw, out_dir=None, progress=False, plots=False)
    assert out.complete, out.error
    D_full, D_red = out.arrays["cell.D"], out.arrays["cell_reduced.D"]
    solved = np.flatnonzero(np.diff(D_full) != 0) + 1
    assert len(solved) >= 10                           # re-solved at (most) frames
    assert np.allclose(D_full[solved], D_red[solved], rtol=1e-2, atol=0)

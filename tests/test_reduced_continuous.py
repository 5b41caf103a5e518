"""ReducedCell's continuous form (issue 14): co-integrated by the hybrid master, the small-
deformation relaxation is the exact step response D(t) = 2 Ca (1 - exp(-t G / eta)), and the
steady state is the nonlinear one of steady_D, as the exact step gives."""
import numpy as np
import pytest

from components.cell.reduced import ReducedCell, steady_D
from cosim.masters import MASTERS
from cosim.system import System


def relax(e, tol, t_end, step, **kw):
    cell = ReducedCell("cell", **kw)
    cell.set_inputs({"strain_rate": e})
    m = MASTERS["hybrid"](System({"cell": cell}, []), step, tolerance=tol)
    trace = []
    m.run(t_end, on_step=lambda t: trace.append((t, cell.get_output("D"))))
    return cell, m, np.array(trace)


@pytest.mark.parametrize("tol", [1e-4, 1e-6])
def test_small_deformation_relaxation_is_the_exact_step_response(tol):
    cell, m, tr = relax(1.0, tol, 2e-5, 1e-6, calibration="none")
    assert m.compiled
    tau, Ca = cell.tau, cell.p.eta * 1.0 / cell.G
    exact = cell.slope * Ca * (1.0 - np.exp(-tr[:, 0] / tau))
    assert np.max(np.abs(tr[1:, 1] - exact[1:])) <= 3 * tol * cell.slope * Ca


def test_steady_state_is_the_nonlinear_one_of_the_exact_step():
    e = 3e4                                  # Ca ~ 0.1 for the 3T3 catalogue entry: D ~ 0.2
    cell, m, tr = relax(e, 1e-6, 5e-4, 1e-4)
    ex = ReducedCell("exact")
    ex.set_inputs({"strain_rate": e})
    ex.do_step(0.0, 1.0)
    Ca = cell.p.eta * e / cell.G
    target = steady_D(Ca, cell.k1, cell.k2, slope=cell.slope)
    assert cell.get_output("D") == pytest.approx(target, rel=1e-5)
    assert ex.get_output("D") == pytest.approx(target, rel=1e-9)


def test_continuous_outputs_equal_the_exact_steps_outputs():
    cell = ReducedCell("cell", D_rest=0.03, angle_rest=0.4, Gamma=3e-5)
    cell.set_inputs({"strain_rate": 30.0, "vorticity": 5.0})
    cell.do_step(0.0, 1e-3)
    assert np.allclose(cell.outputs(0.0, cell.x, cell.u), cell.y, rtol=1e-12, atol=1e-18)

"""The adaptive master on the whole device (hold_and_ramp, ideal camera).

Before the event step in cosim/masters/adaptive.py the run stopped at the cell release
(t = 0.5 s, ``transport.vy``; with the Jacobi base already at t = 0 on the pumps' start):
the controller changes its discrete outputs (release, pump set points) at its sample
instants and the components that step before it see them one macro step later, so the
step H and the two steps H/2 disagree by a jump whatever H.  Here it must complete 1.5 s
past the release and agree with Gauss-Seidel at 1 ms on the cell trajectory.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cosim.run import run_scenario
from cosim.scenario import read_scenario

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "hold_and_ramp.yaml"
COMMON = ["duration=2 s", "components.camera.parameters.fidelity=ideal"]


def _run(*overrides):
    spec, raw = read_scenario(SCENARIO, [*COMMON, *overrides])
    return run_scenario(spec, raw, out_dir=None, progress=False, plots=False)


_JACOBI_FAILS = pytest.mark.xfail(strict=True, reason=(
    "issue 15: with the two-way valve-fluid coupling the valves start at their bias and, while the "
    "pumps start from zero flow, the swept flows of the two slightly different valves set "
    "x_stagnation (imbalance over a near-zero through-flow); the step-doubling error control on the "
    "Jacobi base cannot meet the tolerance near the start.  The Gauss-Seidel base passes since the "
    "tubing became its own component (session 8; the cause was not isolated)."))


@pytest.mark.slow   # ~5 min per case under load
@pytest.mark.parametrize("base", [pytest.param("jacobi", marks=_JACOBI_FAILS), "gauss_seidel"])
def test_adaptive_master_runs_through_the_release_and_agrees_with_gauss_seidel(base):
    # whole master specs: the scenario's own (hybrid, method: Rodas) has options these masters do not take
    ad = _run("master={type: adaptive, step: 2 ms, tolerance: 1e-3, base: %s}" % base)
    assert ad.complete, ad.error
    assert ad.stats["rejected_steps"] < 0.1 * ad.stats["steps"]
    ref = _run("master={type: gauss_seidel, step: 1 ms}")
    assert ref.complete, ref.error
    t, tr = ad.arrays["time"], ref.arrays["time"]
    assert t[-1] == pytest.approx(2.0)
    # the cell left the T-junction (y0 = 3 mm) at the release and moved down the arm
    y = np.interp(tr, t, ad.arrays["transport.y"])
    y_ref = ref.arrays["transport.y"]
    assert y_ref[-1] < 2.9e-3
    # trajectory: within 0.5 % of the distance travelled (GS at 1 ms has its own O(h) error)
    travelled = 3e-3 - y_ref.min()
    assert np.max(np.abs(y - y_ref)) < 5e-3 * travelled
    x = np.interp(tr, t, ad.arrays["transport.x"])
    assert np.max(np.abs(x - ref.arrays["transport.x"])) < 0.05e-6   # x0 = 1 um, held

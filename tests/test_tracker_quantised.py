"""The tracker's models on a quantised strain rate (issue 14, speed): the grid's model error is
within its stated bound, and a grid point's model and discretisations are built once."""
from __future__ import annotations

import math

import numpy as np
import pytest

from components.control.tracker import LinearKalman, SaddleTracker, plain_x_model


@pytest.mark.parametrize("e", [0.7, 3.0, 12.3456, 35.0, 600.0])
def test_the_grid_point_is_within_half_a_step_of_e(e):
    tr = SaddleTracker()
    e_q = tr.quantised(e)
    assert abs(e_q / e - 1.0) <= 0.5 * tr.E_QUANTUM * (1 + 1e-6)
    assert tr.quantised(e_q) == e_q


@pytest.mark.parametrize("e", [5.0, 21.7, 35.0])
def test_one_frame_prediction_error_is_within_the_stated_bound(e):
    """Exact saddle: x - xs grows by exp(e T); on the grid the prediction differs by at most
    |e_q - e| T exp(e T) |x - xs| (first order in the e error)."""
    T = 1 / 60
    tr = SaddleTracker()
    x0 = np.array([0.2e-6, 0.0])
    kq = LinearKalman(*plain_x_model(tr.quantised(e), 0.0, 0.0), [[1, 0]], [[1e-14]], x0, np.eye(2))
    ke = LinearKalman(*plain_x_model(e, 0.0, 0.0), [[1, 0]], [[1e-14]], x0, np.eye(2))
    kq.predict(T)
    ke.predict(T)
    assert ke.x[0] == pytest.approx(x0[0] * math.exp(e * T), rel=1e-12)
    bound = abs(tr.quantised(e) - e) * T * math.exp(e * T) * x0[0]
    assert abs(kq.x[0] - ke.x[0]) <= 1.01 * bound
    assert abs(kq.x[0] - ke.x[0]) <= 0.5 * tr.E_QUANTUM * e * T * math.exp(e * T) * x0[0] * 1.01


def test_a_grid_point_is_built_once_and_its_discretisation_reused():
    built = []

    def x_models(es):
        built.append(np.array(es))
        return tuple(np.stack(M) for M in zip(*(plain_x_model(e, 1e-12, 1e-11) for e in es)))

    tr = SaddleTracker(x_models=x_models)
    T, e = 1 / 60, 20.0
    tr.step(0.0, True, 0.1e-6, 0.0, e)
    for k in range(1, 30):
        # an e estimate that wanders inside +-0.02 % of 20 1/s: one grid point (step 0.1 %)
        tr.step(k * T, True, 0.1e-6, 0.0, e * (1 + 2e-4 * math.sin(k)))
    assert len(built) == 1 and len(tr._models) == 1     # one block, one grid point of it visited
    m = tr.kx.model                                   # every frame interval rounds to one key
    assert len(m.transition) == 1 and len(m.noise) == 1
    assert len(m.table[0]._steps) == 1 and len(m.table[0]._noises) == 1
    tr.step(30 * T, True, 0.1e-6, 0.0, 1.05 * e)       # 5 % away: another block's grid point
    assert len(built) == 2 and tr.kx.model.A[0, 0] == pytest.approx(1.05 * e, rel=6e-4)

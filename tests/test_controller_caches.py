"""The controller's once-per-grid-point caches follow the grid point they were built for: the LQG
gain (per 2 % of e) and the tracker's models (per 1e-3 of ln e) are built with G at the model
valves' gap quantised to ``GAP_QUANTUM``; a new gap grid value must drop them (a gain built with
the old G would be used at the new one), a gap moving inside its grid cell must not."""

from types import SimpleNamespace

import numpy as np

from components.control.controller import GAP_QUANTUM, TrackerController

ROWS = [{"strain_rate": 10.0, "plant_gain": -1.2e-4, "gap": 30e-6, "gap_exponent": 1.0},
        {"strain_rate": 50.0, "plant_gain": -0.4e-4, "gap": 28e-6, "gap_exponent": 1.2}]


def _controller(gap: float) -> TrackerController:
    ctl = TrackerController(name="ctl", law="lqg", frame_rate=60.0, lqg_u_ref=0.5, plant_gain=-1.2e-4,
                            plant_gain_schedule=ROWS, tau_valve=1e-4, tau_hydraulic=0.0)
    ctl.e_model = SimpleNamespace(gap=gap)       # the e model's valve gap is all _follow_gap reads
    ctl._follow_gap()
    return ctl


def _state(ctl, e):
    K = ctl._lqg(e)[0]
    mx = ctl.tracker._models_at(e)[0]
    return K, np.array(mx._transition(1.0 / 60.0)[0])


def test_a_new_gap_grid_value_rebuilds_the_gains_and_models_with_the_new_g():
    e = 21.7
    ctl = _controller(30e-6)
    K_old, Phi_old = _state(ctl, e)
    ctl.e_model.gap = 30e-6 * np.exp(3 * GAP_QUANTUM)             # three grid cells wider
    ctl._follow_gap()
    K_new, Phi_new = _state(ctl, e)
    K_ref, Phi_ref = _state(_controller(30e-6 * np.exp(3 * GAP_QUANTUM)), e)
    assert np.array_equal(K_new, K_ref) and np.array_equal(Phi_new, Phi_ref)
    assert not np.allclose(K_new, K_old, rtol=1e-3, atol=0.0) and not np.allclose(Phi_new, Phi_old, rtol=1e-3, atol=0.0)


def test_a_gap_moving_inside_its_grid_cell_keeps_the_caches():
    e = 21.7
    ctl = _controller(30e-6)
    K, _ = _state(ctl, e)
    models = ctl.tracker._models_at(e)
    ctl.e_model.gap = 30e-6 * np.exp(0.2 * GAP_QUANTUM)
    ctl._follow_gap()
    assert ctl._lqg(e)[0] is K and ctl.tracker._models_at(e) is models

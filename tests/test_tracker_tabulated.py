"""The tracker's models tabulated per block of grid points (issue 14, speed): the batched closed
forms equal the matrix exponentials (scipy's expm of the augmented and Van Loan matrices) and the
per-point modal discretisation at every grid point of a block, on the x and the y models, with a
first-order chain and a second-order (complex) valve; a block whose models are not of the
tabulated form is built point by point; e far outside the main job's range is served exactly."""
from __future__ import annotations

import math

import numpy as np
import pytest

from components.control.design_plant import actuator_stages, estimator_model, van_loan, zoh
from components.control.tracker import (DiscreteModel, ModelBlock, SaddleTracker, TabulatedModel,
                                        plain_y_model, plain_y_models)

T = 1 / 60
DTS = (T, 1e-3, T - 1e-3, 1e-6)          # the frame, the two input segments of a frame, a sliver
LAGS = [(1.07e-4, 0.0, 0.0, 0.0), (2e-3, 5e-3, 0.0, 0.0), (2e-3, 5e-3, 300.0, 0.3)]


def _x_model(lags, jump_at=None):
    """The controller's x model: saddle + lags + offset, G ~ e^-0.8 (the two-way plant), the
    position intensity growing with e (a tuned row), the offset's random walk 100x larger from
    ``jump_at`` on (the robust law's q_bias)."""
    def x_model(e):
        A, B = estimator_model(e, -20e-6 * (e / 20.0) ** -0.8, lags)
        n = A.shape[0]
        Qc = np.zeros((n, n))
        Qc[0, 0] = 1e-12 * (e / 20.0) ** 1.5
        Qc[-1, -1] = 1e-11 if jump_at is None or e < jump_at else 1e-9
        return A, B, Qc
    return x_model


def _matrices(model: DiscreteModel, dt: float):
    Phi, _, Gam = model._transition(dt)
    return np.array(Phi), np.array(Gam), np.array(model._noise(dt))


def _close(got, ref, rel=1e-12):
    return np.abs(got - ref).max() <= rel * np.abs(ref).max()


@pytest.mark.parametrize("lags", LAGS)
@pytest.mark.parametrize("seed", [1, 2])
def test_a_block_equals_expm_and_the_per_point_discretisation(lags, seed):
    """Random blocks over e = 0.5 .. 200 1/s (e T = 0.008 .. 3.3), the jump of q_bias at 30 1/s
    inside the range: every grid point's Phi, Gam, Qd read from its block equal zoh / van_loan
    (scipy expm) and the per-point DiscreteModel to 1e-12 of the matrix's largest entry."""
    x_model = _x_model(actuator_stages(*lags), jump_at=30.0)
    tr = SaddleTracker(x_model=x_model)
    rng = np.random.default_rng(seed)
    Q = tr.E_QUANTUM
    ks = rng.integers(round(math.log(0.5) / Q), round(math.log(200.0) / Q), 12)
    for k in list(ks) + [round(math.log(30.0) / Q)]:
        for j in range(k - k % tr.BLOCK, k - k % tr.BLOCK + tr.BLOCK, 5):
            e_q = math.exp(Q * j)
            mx, my = tr._models_at(e_q)
            assert type(mx) is TabulatedModel and type(my) is TabulatedModel
            for m, (A, B, Qc) in ((mx, x_model(e_q)), (my, plain_y_model(e_q, 1e-12, 1e-11))):
                assert np.array_equal(m.A, A) and np.array_equal(m.B, B) and np.array_equal(m.Qc, Qc)
                exact = DiscreteModel(A, B, Qc)
                for dt in DTS:
                    Phi, Gam, Qd = _matrices(m, dt)
                    assert _close(Phi, zoh(A, B, dt)[0]) and _close(Gam, zoh(A, B, dt)[1])
                    assert _close(Qd, van_loan(A, Qc, dt)[1])
                    for got, ref in zip((Phi, Gam, Qd), _matrices(exact, dt)):
                        assert _close(got, ref)


def test_a_block_is_built_once_with_its_first_visit_and_holds_every_point_of_it():
    """One call of the batched x model per block, the block's BLOCK strain rates passed at once;
    the points of a block share its ModelBlock; a point one block further builds a second one."""
    calls = []
    x_model = _x_model(actuator_stages(2e-3, 5e-3))

    def x_models(es):
        calls.append(np.array(es))
        return tuple(np.stack(M) for M in zip(*map(x_model, es)))
    tr = SaddleTracker(x_model=x_model, x_models=x_models)
    Q, n = tr.E_QUANTUM, tr.BLOCK
    k0 = 3200 - 3200 % n
    models = [tr._models_at(math.exp(Q * k))[0] for k in range(k0, k0 + n)]
    assert len(calls) == 1 and len(calls[0]) == n
    assert np.array_equal(calls[0], [math.exp(Q * k) for k in range(k0, k0 + n)])
    assert len({id(m.table[0]) for m in models}) == 1
    assert [m.table[1] for m in models] == list(range(n))
    tr._models_at(math.exp(Q * (k0 + n)))
    assert len(calls) == 2


@pytest.mark.parametrize("e", [1e-3, 0.02, 400.0])
def test_an_e_far_outside_the_main_jobs_range_is_exact(e):
    """The tables are not a planned range: e at 1e-3, 0.02 and 400 1/s (e T = 6.7) gets its own grid
    point's exact model (not a clipped one)."""
    lags = actuator_stages(2e-3, 5e-3)
    x_model = _x_model(lags)
    tr = SaddleTracker(x_model=x_model)
    e_q = tr.quantised(e)
    mx = tr._models_at(e)[0]
    A, B, Qc = x_model(e_q)
    assert mx.A[0, 0] == e_q
    for dt in (T, 1e-3):
        Phi, Gam, Qd = _matrices(mx, dt)
        assert _close(Phi, zoh(A, B, dt)[0]) and _close(Gam, zoh(A, B, dt)[1])
        assert _close(Qd, van_loan(A, Qc, dt)[1], 1e-11)


def test_models_not_of_the_tabulated_form_are_built_point_by_point():
    """A tail that changes with e (a lag tau ~ 1/e) or a saddle row coupled below the diagonal
    is not tabulated: ModelBlock.build refuses the stack and the tracker builds each visited
    grid point as its own DiscreteModel, equal to expm."""
    def varying_tail(e):
        A, B = estimator_model(e, -20e-6, actuator_stages(0.04 / e, 0.0))
        return A, B, np.diag([1e-12, 0.0, 1e-11])

    def coupled(e):
        A, B, Qc = varying_tail(e)
        A = A.copy()
        A[1, 0] = 0.5
        return A, B, Qc
    for x_model in (varying_tail, coupled):
        es = np.exp(np.linspace(1.0, 2.0, 4))
        assert ModelBlock.build(*(np.stack(M) for M in zip(*map(x_model, es)))) is None
        tr = SaddleTracker(x_model=x_model)
        e_q = tr.quantised(20.0)
        mx = tr._models_at(20.0)[0]
        assert type(mx) is DiscreteModel
        A, B, _ = x_model(e_q)
        assert _close(_matrices(mx, T)[0], zoh(A, B, T)[0])


def test_the_stacked_y_models_are_the_point_models():
    es = np.exp(np.linspace(-1.0, 5.0, 9))
    A, B, Qc = plain_y_models(es, 1e-12, 3e-11)
    for i, e in enumerate(es):
        for got, ref in zip((A[i], B[i], Qc[i]), plain_y_model(e, 1e-12, 3e-11)):
            assert np.array_equal(got, ref)


@pytest.mark.parametrize("lags", [dict(tau_valve=1e-4, tau_hydraulic=0.0), dict(tau_valve=2e-3, tau_hydraulic=5e-3),
                                  dict(valve_fn=300.0, valve_zeta=0.3, tau_hydraulic=5e-3)])
def test_the_controllers_stacked_x_models_are_its_point_models_to_the_bit(lags):
    """TrackerController._x_models (the bilinear parts of estimator_model in e and e G, the
    noise per point) gives the same numbers as _x_model at every e of a block: the scheduled law
    across its switch (q_bias jumps there), G from a two-row gain schedule."""
    from components.control.controller import TrackerController
    rows = [{"strain_rate": 10.0, "plant_gain": -1.2e-4}, {"strain_rate": 50.0, "plant_gain": -0.4e-4}]
    ctl = TrackerController(name="ctl", law="scheduled", frame_rate=60.0, plant_gain=-1.2e-4,
                            plant_gain_schedule=rows, robust_above=30.0, lqg_u_ref=0.5,
                            robust_schedule=[{"strain_rate": 30.0, "coefficients": [1.0, 0.0, 0.0]}], **lags)
    ctl.setup()
    es = np.exp(np.linspace(math.log(2.0), math.log(80.0), 64))
    A, B, Qc = ctl._x_models(es)
    assert len(set(Qc[:, -1, -1])) == 2                  # both sides of the switch
    for i, e in enumerate(es):
        for got, ref in zip((A[i], B[i], Qc[i]), ctl._x_model(e)):
            assert np.array_equal(got, ref)


def test_a_block_with_noise_on_every_state_equals_van_loan():
    """The batched Qd is the general formula, not the tracker's two noise entries: a random
    positive semi-definite Qc per model over a block with the complex second-order valve."""
    lags = actuator_stages(2e-3, 5e-3, 300.0, 0.3)
    rng = np.random.default_rng(4)
    es = np.exp(np.linspace(math.log(3.0), math.log(90.0), 16))
    A = np.stack([estimator_model(e, -20e-6, lags)[0] for e in es])
    B = np.stack([estimator_model(e, -20e-6, lags)[1] for e in es])
    L = rng.standard_normal((len(es),) + A.shape[1:]) * 1e-6
    Qc = L @ L.transpose(0, 2, 1)
    block = ModelBlock.build(A, B, Qc)
    for dt in DTS:
        Qd = block.noise(dt)
        for i in range(len(es)):
            assert _close(Qd[i], van_loan(A[i], Qc[i], dt)[1])

"""The tracker's models interpolated in ln e between exact nodes (issue 14, speed): the
interpolated discretisations equal the exact ones at the grid point to a small fraction of
what the grid's own quantisation moves them, and a jump of the model between two nodes (the
scheduled law's switch of q_bias) is built exactly, not interpolated across."""
from __future__ import annotations

import math

import numpy as np
import pytest

from components.control.design_plant import actuator_stages, estimator_model
from components.control.tracker import DiscreteModel, InterpolatedModel, SaddleTracker

T = 1 / 60
DTS = (T, 1e-3, T - 1e-3)          # the frame, the two input segments of a frame


def _x_model(lags, jump_at=None):
    """The controller's x model: saddle + lags + offset, G ~ e^-0.8 (the two-way plant), the
    offset's random walk 100x larger from ``jump_at`` on (the robust law's q_bias)."""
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


@pytest.mark.parametrize("lags", [(2e-3, 5e-3, 0.0, 0.0), (2e-3, 5e-3, 300.0, 0.3)])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_interpolated_discretisation_is_within_a_tenth_of_the_grids_own_error(lags, seed):
    """At random grid points over e = 0.5 .. 200 1/s (e T = 0.008 .. 3.3): |D_interp - D_exact|
    <= 0.1 |D(e_q) - D(e_q exp(Q / 2))| + 1e-12 max|D| for D = Phi, Gam, Qd and every interval
    (max-abs over the matrix), where the right side's first term is what quantising e to the grid
    (half a step Q) already moves D; so interpolation adds at most a tenth to that error."""
    x_model = _x_model(actuator_stages(*lags))
    tr = SaddleTracker(x_model=x_model)
    rng = np.random.default_rng(seed)
    Q = tr.E_QUANTUM
    ks = rng.integers(round(math.log(0.5) / Q), round(math.log(200.0) / Q), 40)
    interpolated = 0
    for k in ks:
        e_q = math.exp(Q * k)
        mx, my = tr._models_at(e_q)
        interpolated += isinstance(mx, InterpolatedModel)
        for m, exact, shifted in ((mx, DiscreteModel(*x_model(e_q)), DiscreteModel(*x_model(e_q * math.exp(0.5 * Q)))),
                                  (my, DiscreteModel(*tr._continuous(e_q)[1]),
                                   DiscreteModel(*tr._continuous(e_q * math.exp(0.5 * Q))[1]))):
            for dt in DTS:
                for got, ref, half_step in zip(_matrices(m, dt), _matrices(exact, dt), _matrices(shifted, dt)):
                    bound = 0.1 * np.abs(half_step - ref).max() + 1e-12 * np.abs(ref).max()
                    assert np.abs(got - ref).max() <= bound
    assert interpolated >= 30           # the interpolated path is the one tested (not all nodes)


def test_a_jump_between_two_nodes_is_built_exactly():
    """q_bias jumps at e = 25 1/s: the grid points of the node interval holding 25 are exact
    models equal to a fresh DiscreteModel to the bit; an interval away they are interpolated."""
    x_model = _x_model(actuator_stages(2e-3, 5e-3), jump_at=25.0)
    tr = SaddleTracker(x_model=x_model)
    Q, n = tr.E_QUANTUM, tr.NODE_STEP
    k_jump = math.log(25.0) / Q
    k0 = int(k_jump) - int(k_jump) % n
    for k in range(k0 + 1, k0 + n):
        e_q = math.exp(Q * k)
        mx = tr._models_at(e_q)[0]
        assert type(mx) is DiscreteModel
        for got, ref in zip(_matrices(mx, T), _matrices(DiscreteModel(*x_model(e_q)), T)):
            assert np.array_equal(got, ref)
    assert isinstance(tr._models_at(math.exp(Q * (k0 + 3 * n + 3)))[0], InterpolatedModel)
    assert isinstance(tr._models_at(math.exp(Q * (k0 - 2 * n + 5)))[0], InterpolatedModel)


def test_nodes_are_exact_and_shared_by_the_interval():
    """A node's models are exact DiscreteModels; every grid point of one interval interpolates
    between the same two node objects (built once)."""
    built = []
    x_model = _x_model(actuator_stages(2e-3, 5e-3))

    def counting(e):
        built.append(e)
        return x_model(e)
    tr = SaddleTracker(x_model=counting)
    Q, n = tr.E_QUANTUM, tr.NODE_STEP
    k0 = 3000 - 3000 % n
    models = [tr._models_at(math.exp(Q * k))[0] for k in range(k0, k0 + n + 1)]
    assert type(models[0]) is DiscreteModel and type(models[-1]) is DiscreteModel
    assert all(m.nodes[0] is models[0] and m.nodes[1] is models[-1] for m in models[1:-1])
    assert len(built) == 3              # the two nodes and the interval's midpoint check


def _linear_between_numpy(M, M_lo, M_hi, w, tol, n_step):
    """The check as the numpy expression it is documented by (the reference; inf - inf is NaN)."""
    M = np.asarray(M, float)
    with np.errstate(invalid="ignore"):
        return bool((np.abs(M_lo + w * (M_hi - M_lo) - M)
                     <= np.maximum(tol * np.abs(M).max(), np.abs(M_hi - M_lo) / (2 * n_step))).all())


def test_the_linearity_check_on_floats_gives_the_numpy_expressions_answer():
    """_linear_between (element by element on floats) against the numpy expression: random
    3 x 3, 3 x 1 and 2 x 2 triples around the bound (every element 0.3, 0.99, 1, 1.01 or 3 bounds
    off, either sign), a jump, and NaN / inf entries in each of M, M_lo, M_hi; both answers occur."""
    from components.control.tracker import _linear_between
    rng = np.random.default_rng(7)
    answers = []
    for shape in [(3, 3), (3, 1), (2, 2)]:
        for _ in range(300):
            lo = rng.standard_normal(shape) * 10.0 ** rng.integers(-12, 3)
            hi = lo * (1.0 + 0.01 * rng.standard_normal(shape))
            w = float(rng.choice([0.5, 0.125, rng.random()]))
            tol, n_step = 1e-4, int(rng.choice([1, 8, 16]))
            mid = lo + w * (hi - lo)
            bound = np.maximum(tol * np.abs(mid).max(), np.abs(hi - lo) / (2 * n_step))
            M = mid + bound * float(rng.choice([0.3, 0.99, 1.0, 1.01, 3.0])) * rng.choice([-1.0, 1.0], shape)
            cases = [M, np.where(rng.random(shape) < 0.2, M + 100.0 * np.abs(M).max(), M)]
            for bad in (np.nan, np.inf, -np.inf):
                for which in range(3):
                    trio = [M.copy(), lo.copy(), hi.copy()]
                    trio[which].flat[rng.integers(trio[which].size)] = bad
                    got = _linear_between(trio[0], trio[1], trio[2], w, tol, n_step)
                    assert got == _linear_between_numpy(trio[0], trio[1], trio[2], w, tol, n_step)
            for C in cases:
                got = _linear_between(C, lo, hi, w, tol, n_step)
                assert got == _linear_between_numpy(C, lo, hi, w, tol, n_step)
                answers.append(got)
    assert 0.2 < np.mean(answers) < 0.5

"""The tracker's modal discretisation against the matrix exponentials it replaces (issue 14)."""
import numpy as np
import pytest

from components.control.design_plant import actuator_stages, estimator_model, van_loan, zoh
from components.control.tracker import LinearKalman, plain_y_model


def _kalman(A, B, Qc):
    n = A.shape[0]
    return LinearKalman(A, B, Qc, np.eye(1, n), [[1e-13]], np.zeros(n), np.eye(n))


@pytest.mark.parametrize("lags", [(1e-4, 0.0, 0.0, 0.0), (2e-3, 5e-3, 0.0, 0.0), (2e-3, 5e-3, 300.0, 0.3)])
@pytest.mark.parametrize("e", [0.1, 18.5, 46.0, 200.0])
def test_modal_equals_van_loan_and_zoh(lags, e):
    """Phi, Qd and Gamma in the eigenbasis equal expm of the Van Loan / augmented matrices to
    round-off, over the strain rates and frame intervals the tracker sees."""
    A, B = estimator_model(e, -2e-6, actuator_stages(*lags))
    n = A.shape[0]
    Qc = np.zeros((n, n))
    Qc[0, 0], Qc[-1, -1] = 1e-12, 1e-11
    k = _kalman(A, B, Qc)
    assert k._modal_basis()            # diagonalisable: the modal path is the one tested
    for dt in (1e-6, 1e-3, 1 / 60, 0.1 if e < 100 else 0.05):
        Phi, Qd, Gam = k._disc(dt)
        Phi0, Qd0 = van_loan(A, Qc, dt)
        Gam0 = zoh(A, B, dt)[1]
        for got, ref in ((Phi, Phi0), (Qd, Qd0), (Gam, Gam0)):
            assert np.abs(got - ref).max() <= 1e-12 * np.abs(ref).max()


def test_defective_model_falls_back_to_expm():
    """A critically damped stage (a repeated eigenvalue, not diagonalisable) is not done modally."""
    A, B = estimator_model(20.0, -2e-6, actuator_stages(2e-3, 0.0, 300.0, 1.0))
    Qc = np.eye(A.shape[0]) * 1e-12
    k = _kalman(A, B, Qc)
    assert k._modal_basis() is False
    Phi, Qd, Gam = k._disc(1 / 60)
    assert np.allclose(Phi, van_loan(A, Qc, 1 / 60)[0], rtol=1e-14, atol=0)


def test_plain_y_model_zero_eigenvalue():
    """The random-walk state (eigenvalue 0) integrates to dt: Qd of ys is q_ys dt exactly."""
    A, B, Qc = plain_y_model(30.0, 1e-12, 1e-11)
    Phi, Qd, _ = _kalman(A, B, Qc)._disc(0.02)
    assert Qd[1, 1] == pytest.approx(1e-11 * 0.02, rel=1e-13)
    assert Phi[0, 0] == pytest.approx(np.exp(-30.0 * 0.02), rel=1e-14)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_block_triangular_closed_form_equals_expm_with_dense_noise(seed):
    """The closed-form eigenbasis of A = [[a, r'], [0, A2]] (the first row on top of a tail with
    a complex pair) and the tail-shared Phi, Gam and Qd equal the matrix exponentials, with a
    dense Qc coupling the first state to the tail, and the same tail reused at another a."""
    rng = np.random.default_rng(seed)
    A2 = np.array([[-40.0, -300.0, 0.0], [300.0, -40.0, 0.0], [0.0, 25.0, -60.0]])
    B = rng.normal(size=(4, 1))
    L = rng.normal(size=(4, 4)) * 1e-6
    Qc = L @ L.T
    for a in (18.5, -7.0):
        A = np.zeros((4, 4))
        A[0, 0], A[0, 1:], A[1:, 1:] = a, rng.normal(size=3) * 50.0, A2
        k = _kalman(A, B, Qc)
        assert k._modal_basis() and k.model.block is not None      # the closed-form path
        for dt in (1e-3, 1 / 60):
            Phi, Qd, Gam = k._disc(dt)
            Phi0, Qd0 = van_loan(A, Qc, dt)
            Gam0 = zoh(A, B, dt)[1]
            for got, ref in ((Phi, Phi0), (Qd, Qd0), (Gam, Gam0)):
                assert np.abs(got - ref).max() <= 1e-11 * np.abs(ref).max()

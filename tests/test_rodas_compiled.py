"""The compiled RODAS4 step (cosim.masters.compiled_rodas) is the Python step of
cosim.masters.rodas to round-off, keeps the hybrid master's event location, is cached outside
the run, and falls back to the Python step when no C compiler works."""
import casadi as ca
import numpy as np
import pytest

from cosim.component import ComponentError
from cosim.examples.bouncing_ball import BouncingBall, impact_times
from cosim.examples.oscillator import exact_solution as oscillator_exact
from cosim.examples.stiff_damper import exact_solution as damper_exact
from cosim.masters import MASTERS
from cosim.masters.compiled_rodas import CompiledRodas, kernel_for
from cosim.masters.rodas import Rodas
from cosim.system import System

# the two-mass oscillator and the mass on the stiff hydraulic damper (time constant R C = 1e-7 s)
# as linear ODEs dX/dt = A X, the matrices of the examples' exact solutions
OSCILLATOR = (np.array([[0, 1, 0, 0], [-110.0, 0, 100, 0], [0, 0, 0, 1], [100, 0, -110, 0]]),
              np.array([1.0, 0, 0, 0]), oscillator_exact)
DAMPER = (np.array([[0.0, 1.0, 0.0], [-1e4, 0.0, -2e-3], [0.0, 5e15, -1e7]]), np.array([1e-3, 0, 0]), damper_exact)


@pytest.fixture(autouse=True)
def cache(tmp_path_factory, monkeypatch):
    folder = tmp_path_factory.getbasetemp() / "cosim_cache"
    monkeypatch.setenv("COSIM_CACHE_DIR", str(folder))
    return folder / "rodas"


def block_functions(A, forcing):
    """F = A X + P sin(20 t) e_1 (a time-dependent term: F_t enters the stages), J = A, F_t."""
    t, X, P = ca.SX.sym("t"), ca.SX.sym("X", len(A)), ca.SX.sym("P", 1)
    e1 = np.eye(len(A))[:, 1]
    dX = ca.mtimes(ca.DM(A), X) + P[0] * ca.sin(20 * t) * ca.DM(e1) * forcing
    return (ca.Function("block_F", [t, X, P], [dX]), ca.Function("block_J", [t, X, P], [ca.densify(ca.jacobian(dX, X))]),
            ca.Function("block_Ft", [t, X, P], [ca.densify(ca.jacobian(dX, t))]))


def solvers(system, forcing, rtol, first_step, t_bound):
    A, X0, _exact = system
    F, J, Ft = block_functions(A, forcing)
    kernel = kernel_for(F, J, Ft)
    assert kernel is not None
    p = np.array([0.3])
    fun = lambda t, y: np.asarray(F(t, y, p)).ravel()  # noqa: E731
    atol = rtol * np.maximum(np.abs(X0), 1e-3 * np.abs(X0).max())
    python = Rodas(fun, 0.0, X0, t_bound, lambda t, y: np.asarray(J(t, y, p)), rtol=rtol, atol=atol,
                   first_step=first_step, time_derivative=lambda t, y: np.asarray(Ft(t, y, p)).ravel())
    return python, CompiledRodas(kernel, fun, 0.0, X0, t_bound, p, rtol=rtol, atol=atol, first_step=first_step), kernel


@pytest.mark.parametrize("system, first_step, t_bound", [(OSCILLATOR, 0.05, 1.0), (DAMPER, 1e-3, 0.05)],
                         ids=["oscillator", "stiff_pair"])
def test_compiled_step_is_the_python_step_to_round_off(system, first_step, t_bound):
    """Same stages, error norm, rejections and step control: over 20 steps the times, step sizes
    and states agree to 1e-8 (relative).  That is round-off: the first steps are rejected (the
    stiff pair's 10 times, from 1e4 x its time constant) and each rejection's error estimate
    carries it on; one ulp in the stiff pair's x0 moves the Python step's own times by 4e-10,
    its step sizes by 1e-9 and its states by 8e-10 (measured), the compiled step is as far."""
    python, compiled, _kernel = solvers(system, 1.0, 1e-6, first_step, t_bound)
    scale = np.abs(system[1]).max() * (1e4 if system is DAMPER else 1.0)   # the damper's pressure: ~10 Pa per um
    hs = []
    for _ in range(20):
        python.step()
        compiled.step()
        assert compiled.t == pytest.approx(python.t, rel=1e-8, abs=0)
        assert compiled.h_abs == pytest.approx(python.h_abs, rel=1e-8)
        assert np.max(np.abs(compiled.y - python.y)) <= 1e-8 * max(scale, np.abs(python.y).max())
        assert compiled.dense_output()(0.5 * (compiled.t_old + compiled.t)) == pytest.approx(
            python.dense_output()(0.5 * (python.t_old + python.t)), rel=1e-8, abs=1e-8 * scale)
        hs.append(compiled.t - compiled.t_old)
    if system is DAMPER:
        assert hs[0] < 0.2 * first_step      # rejected at least once


@pytest.mark.parametrize("system, rtol, t_end", [(OSCILLATOR, 1e-7, 1.0), (DAMPER, 1e-7, 0.05)], ids=["oscillator", "stiff_pair"])
def test_compiled_step_integrates_to_the_exact_solution(system, rtol, t_end):
    """Unforced: the end state against the matrix exponential within 100 rtol (a local
    tolerance over ~100 steps), in the states' own scale."""
    _python, compiled, _kernel = solvers(system, 0.0, rtol, None, t_end)
    while compiled.status == "running":
        compiled.step()
    exact = system[2](t_end)[0]
    scale = np.abs(system[2](np.linspace(0, t_end, 50))).max(axis=0)
    assert np.max(np.abs(compiled.y - exact) / scale) < 100 * rtol


def test_the_library_is_cached_outside_the_run_per_block_signature(cache):
    """A second build of the same functions is a cache hit (no compile); other equations give
    another library."""
    first = kernel_for(*block_functions(OSCILLATOR[0], 1.0))
    again = kernel_for(*block_functions(OSCILLATOR[0], 1.0))
    other = kernel_for(*block_functions(2 * OSCILLATOR[0], 1.0))
    assert first.path == again.path != other.path
    assert again.compile_s == 0.0
    assert first.path.parent == cache


def ball_impacts(**options):
    ball = BouncingBall("b")
    m = MASTERS["hybrid"](System({"b": ball}, []), 0.5, tolerance=1e-6, method="Rodas", **options)
    m.run(3.5)
    return np.array(ball.impacts), m.stats.extra


def test_hybrid_master_locates_the_bounces_with_the_compiled_step():
    """The compiled block of the bouncing ball steps in C; the impacts are those of the Python
    step to 1e-12 s and the exact ones to 1e-9 s."""
    fast, stats = ball_impacts()
    slow, slow_stats = ball_impacts(compiled_step=False)
    assert stats["compiled_step"] and not slow_stats["compiled_step"]
    assert len(fast) == len(slow) >= 5
    assert np.max(np.abs(fast - slow)) < 1e-12
    assert np.max(np.abs(fast - impact_times(len(fast)))) < 1e-9


@pytest.mark.parametrize("indicator", ["compiled", "called_back"])
def test_the_step_loop_in_c_runs_to_the_next_event_as_the_python_loop(monkeypatch, indicator):
    """One C call (``rodas_run``) integrates to the bound or to the step whose end shows the sign
    change, the ball's indicator compiled or called back in Python: the same steps and impacts as
    one call per step, to 1e-12 s, exact to 1e-9 s, in fewer calls than steps."""
    if indicator == "called_back":
        monkeypatch.setattr(BouncingBall, "casadi_indicators", lambda self: None)
    calls = []
    run = CompiledRodas.run
    monkeypatch.setattr(CompiledRodas, "run", lambda self, *a: calls.append(1) or run(self, *a))
    looped, stats = ball_impacts()
    stepped, step_stats = ball_impacts(compiled_loop=False)
    assert stats["solver_steps"] == step_stats["solver_steps"] > 2 * len(calls) > 0
    assert len(looped) == len(stepped) >= 5
    assert np.max(np.abs(looped - stepped)) < 1e-12
    assert np.max(np.abs(looped - impact_times(len(looped)))) < 1e-9


def test_the_step_loop_in_c_keeps_the_step_count_bound():
    ball = BouncingBall("b")
    m = MASTERS["hybrid"](System({"b": ball}, []), 0.5, tolerance=1e-6, method="Rodas", max_steps=7)
    with pytest.raises(ComponentError, match="max_steps = 7"):
        m.run(3.5)
    assert m._loop_in_c and m.solver_steps == 8


def test_without_a_compiler_the_master_falls_back_to_the_python_step(monkeypatch, tmp_path, caplog):
    monkeypatch.setenv("COSIM_CACHE_DIR", str(tmp_path))      # empty: a miss needs the compiler
    monkeypatch.setenv("CC", str(tmp_path / "no_such_cc"))
    assert kernel_for(*block_functions(OSCILLATOR[0], 1.0)) is None
    assert "no compiled RODAS4 step" in caplog.text
    impacts, stats = ball_impacts()
    assert not stats["compiled_step"]
    assert np.max(np.abs(impacts - impact_times(len(impacts)))) < 1e-9


def test_a_block_casadi_cannot_generate_c_for_falls_back_too(monkeypatch, caplog):
    import cosim.masters.compiled_rodas as compiled_rodas

    def unsupported(*_functions):
        raise RuntimeError("code generation not supported")
    monkeypatch.setattr(compiled_rodas, "source", unsupported)
    assert kernel_for(*block_functions(OSCILLATOR[0], 1.0)) is None
    assert "code generation" in caplog.text

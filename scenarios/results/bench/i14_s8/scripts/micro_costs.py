import timeit, numpy as np
from cosim.run import prepare
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN
spec, _ = read_scenario(SCEN / "hold_and_ramp.yaml", ["components.camera.parameters.fidelity=ideal", "duration=2 s",
                                                      "master={type: hybrid, step: 50 ms, tolerance: 1e-3, jit: true, method: Rodas}"])
system, refs, pruned, m = prepare(spec)
m.run(2.0)
t = 2.0
N = 2000
def per(f): return timeit.timeit(f, number=N) / N * 1e6
print("check_finite us", per(lambda: system.check_finite(t)))
print("watch.check us", per(lambda: m._watch.check(t)))
print("coupling_values us", per(lambda: system.coupling_values()))
print("propose us", per(lambda: m.propose(t, 100.0)))
print("outside_inputs us", per(lambda: m.block.outside_inputs()))
print("refresh us", per(lambda: m._refresh()))
print("block.load us", per(lambda: m.block.load(t, m._X)))
print("apply_time_events us", per(lambda: m.block.apply_time_events(t, m._X)))
print("latch us", per(lambda: m.block.latch(t)))
print("next_latch us", per(lambda: m.block.next_latch(t)))
print("_bound us", per(lambda: m._bound(t)))
print("indicators us", per(lambda: m.block.indicators(t, m._X)))
print("rhs us", per(lambda: m.block.rhs(t, m._X)))
print("jac us", per(lambda: m.block.jacobian(t, m._X)))
from cosim.masters.rodas import Rodas
print("Rodas init us", per(lambda: Rodas(m.block.rhs, t, m._X, t + 1.0, jac=lambda a, b: m.block.jacobian(a, b), rtol=1e-4, atol=1e-4 * m._scale, first_step=1e-3)))
s = Rodas(m.block.rhs, t, m._X, t + 1e3, jac=lambda a, b: m.block.jacobian(a, b), rtol=1e-4, atol=1e-4 * m._scale, first_step=1e-4, time_derivative=m.block.compiled.time_derivative)
import time as _t
c0 = _t.perf_counter(); k = 0
while s.status == "running" and k < 2000:
    s.step(); k += 1
print("Rodas step us", (_t.perf_counter() - c0) / k * 1e6, k, s.status, s.t)
print("events(no due) us", per(lambda: m._events(t)))
rec_calls = []
print("n comps", len(system.components), "couplings", len(system.coupling_refs), "outside", len(m.block.compiled.outside))
c = m.block.compiled
print("set_outside us", per(lambda: c.set_outside()))
print("G us", per(lambda: c._G()))
print("discrete_state us", [per(lambda k=k: m.block.comps[k].discrete_state()) for k in c.discrete])
print("time_events per comp us", [(cc.name, round(per(lambda cc=cc: cc.time_event(t, cc.x.copy(), cc.u)), 1)) for cc in m.block.comps])
def loop():
    Y, U = c._G()
    Y, U = Y.ravel(), U.ravel()
    for comp, sl, ys, us in c._parts:
        comp.x = m._X[sl].copy(); comp.t = t; comp.y[:] = Y[ys]; comp.u[:] = U[us]; comp.du.fill(0.0)
print("G+loop us", per(loop))
print("watch pieces")
w = m._watch
y = system.coupling_values()
print(" sign ops us", per(lambda: (np.sign(y) == -np.sign(y)) & (y != 0) & (np.abs(y) > np.abs(y))))

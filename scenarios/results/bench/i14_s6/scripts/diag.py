import sys, numpy as np
from cosim.scenario import read_scenario, build_system
from cosim.run import make_master
from components.studies.benchmarks import SCEN, FLUIDIC_SIGNALS
t_stop = float(sys.argv[1])
spec, raw = read_scenario(SCEN / "bench_fluidic_valve.yaml", ["duration=0.05 s", "summary={}",
   "master={type: adaptive, step: 1 ms, tolerance: 0.01, base: gauss_seidel, control: global, min_step: 1e-11 s}"])
system, refs, pruned = build_system(spec)
m = make_master(spec, system)
m.horizon = 0.05
m.initialize(0.0)
t = 0.0
while t < t_stop:
    t += m.advance(t, m.propose(t, 0.05))
print("t", t, "event", m._event)
base = m.base
snap = base.get_state()
for h in [1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 1e-6]:
    base.set_state(snap)
    base._advance(t, h); yf = m.controlled_values(); base.set_state(snap)
    base._advance(t, h/2); y1 = m.controlled_values(); base._advance(t+h/2, h/2); yh = m.controlled_values()
    nom = m._nominal.copy()
    r = m._error_ratio(yf, y1, yh, h); m._nominal = nom
    idx = np.argsort(r)[::-1][:4]
    print(f"h {h:g}: " + "; ".join(f"{m.coupled[i][0]}.{m.coupled[i][1]} {r[i]:.3g} (mean {m._mean[i]})" for i in idx))
base.set_state(snap)

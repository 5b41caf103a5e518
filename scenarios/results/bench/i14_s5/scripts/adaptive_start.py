import numpy as np
from cosim.scenario import read_scenario
import cosim.run as R
spec, raw = read_scenario("scenarios/bench_fluidic_valve.yaml", ["duration=0.15 s", "master={type: adaptive, step: 1 ms, tolerance: 1e-2, base: gauss_seidel, control: global, min_step: 1e-7 s}"])
system, refs, pruned, m = R.prepare(spec)
m.horizon = 0.15
m.initialize(0.0)
h0 = m.propose(0.0, 0.15); print("first proposal", h0, "event", m._event)
d = m._advance(0.0, h0); print("event step", d)
t = d
base = m.base
names = m.coupled
snap = base.get_state()
for h in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7]:
    base.set_state(snap)
    base._advance(t, h); yf = m.controlled_values()
    base.set_state(snap)
    base._advance(t, h/2); base._advance(t+h/2, h/2); yh = m.controlled_values()
    scale = m.atol + m.rtol*np.maximum(np.abs(yh), m._nominal)
    ratio = np.abs(yf-yh)/(scale*h/m.horizon)
    w = np.argsort(ratio)[::-1][:3]
    print(f"h={h:g}", [(names[i], f"{ratio[i]:.3g}", f"dy={abs(yf-yh)[i]:.3g}", f"y={yh[i]:.3g}", f"nom={m._nominal[i]:.3g}") for i in w])
base.set_state(snap)

"""The adaptive master's step-doubling ratio of pump_main.q at t = 1e-7 s on bench_fluidic_valve against
h, with the reference run's peak |y| as every output's nominal (oracle): a ratio that does not fall
with h means no step size meets the tolerance.  python adaptive_pump_q.py"""
import numpy as np
from components.studies.benchmarks import SCEN, run
from cosim.scenario import read_scenario
import cosim.run as R

base = ["duration=0.15 s", "summary={}", "outputs=null"]
_, ref, err, _ = run(SCEN / "bench_fluidic_valve.yaml", base + ["master={type: monolithic, step: 1 ms, rtol: 1e-8}"])
spec, raw = read_scenario(SCEN / "bench_fluidic_valve.yaml", base + [
    "master={type: adaptive, step: 1 ms, tolerance: 1e-2, base: gauss_seidel, control: global, min_step: 1e-7 s}"])
system, refs, pruned, m = R.prepare(spec)
m.horizon = 0.15
m.initialize(0.0)
m._advance(0.0, m.propose(0.0, 0.15))        # the event step at t0
m._nominal = np.maximum(m._nominal, [np.max(np.abs(ref.get(f"{n}.{v}", [0.0]))) for n, v in m.coupled])
t, base_m, snap = 1e-7, m.base, m.base.get_state()
k = m.coupled.index(("pump_main", "q"))
for h in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7]:
    base_m.set_state(snap); base_m._advance(t, h); yf = m.controlled_values()
    base_m.set_state(snap); base_m._advance(t, h / 2); base_m._advance(t + h / 2, h / 2); yh = m.controlled_values()
    scale = m.atol + m.rtol * np.maximum(np.abs(yh), m._nominal)
    ratio = np.abs(yf - yh) / (scale * h / m.horizon)
    print(f"h = {h:g} s: pump_main.q one step {yf[k]:.4g}, two half steps {yh[k]:.4g} m^3/s, ratio {ratio[k]:.3g}; "
          f"largest ratio elsewhere {np.max(np.delete(ratio, k)):.3g} ({m.coupled[int(np.argmax(np.where(np.arange(len(ratio)) == k, -1, ratio)))]})")

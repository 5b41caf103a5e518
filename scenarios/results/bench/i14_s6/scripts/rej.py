import sys, numpy as np, collections
from cosim.scenario import read_scenario, build_system
from cosim.run import make_master
from components.studies.benchmarks import SCEN
tol = float(sys.argv[1]); T = float(sys.argv[2])
spec, raw = read_scenario(SCEN / "bench_fluidic_valve.yaml", [f"duration={T} s", "summary={}",
   "master={type: adaptive, step: 1 ms, tolerance: %g, base: gauss_seidel, control: global, min_step: 1e-7 s}" % tol])
system, refs, pruned = build_system(spec)
m = make_master(spec, system)
log = []
orig = m._error_ratio
def wrapped(yf, y1, yh, h, _t=[0]):
    r = orig(yf, y1, yh, h)
    i = int(np.argmax(r)); log.append((h, float(r[i]), m.coupled[i]))
    return r
m._error_ratio = wrapped
orig_adv = m._advance
def adv(t, h):
    n0 = len(log); taken = orig_adv(t, h)
    for e in log[n0:]:
        rec.append((t,) + e)
    return taken
rec = []
m._advance = adv
m.run(T)
print("steps", m.stats.steps, "rej", m.stats.rejected_steps, m.stats.extra)
rej = [r for r in rec if r[2] > 1]
c = collections.Counter((round(r[0], 3), r[3]) for r in rej)
for k, v in c.most_common(15): print(k, v)
ts = np.array([r[0] for r in rej])
print(np.histogram(ts, bins=10, range=(0, T)))

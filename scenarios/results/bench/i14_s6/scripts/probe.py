import sys, math, time
from components.studies.benchmarks import run, errors, master_override, SCEN, FLUIDIC_SIGNALS
dur = sys.argv[1]; tols = [float(x) for x in sys.argv[2].split(",")]; kinds = sys.argv[3].split(",")
base = [f"duration={dur}", "outputs=[%s]" % ", ".join(FLUIDIC_SIGNALS), "summary={}"]
w, ref, err, out = run(SCEN / "bench_fluidic_valve.yaml", base + ["master={type: monolithic, step: 1 ms, rtol: 1e-10}"])
print("ref", w, err, flush=True)
for kind in kinds:
    for tol in tols:
        ov = master_override(kind, tol, None)
        if len(sys.argv) > 4: ov = ov.replace("min_step: 1e-7 s", sys.argv[4])
        w, arr, err, out = run(SCEN / "bench_fluidic_valve.yaml", base + [ov])
        es = errors(arr, ref, FLUIDIC_SIGNALS) if not err else {}
        e = max(es.values()) if es else math.inf
        worst = max(es, key=es.get) if es else ""
        print(f"{kind} tol {tol:g}: wall {w:.1f} s steps {out.stats['steps']} rej {out.stats['rejected_steps']} error {e:.3g} ratio {e/tol:.3g} worst {worst} {err or ''}", flush=True)

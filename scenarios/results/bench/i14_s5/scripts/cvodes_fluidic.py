"""Work-precision of the hybrid master's Radau and CVODES on bench_fluidic_valve (0.15 s), against the
bench's monolithic reference (rtol 1e-8), interleaved in one process: python cvodes_fluidic.py."""
from components.studies.benchmarks import FLUIDIC_SIGNALS, SCEN, errors, run

base = ["duration=0.15 s", "outputs=[%s]" % ", ".join(FLUIDIC_SIGNALS), "summary={}"]
_, ref, err, _ = run(SCEN / "bench_fluidic_valve.yaml", base + ["master={type: monolithic, step: 1 ms, rtol: 1e-8}"])
assert not err, err
for tol in (1e-3, 1e-5, 1e-7):
    for method in ("Radau", "CVODES"):
        wall, arr, err, out = run(SCEN / "bench_fluidic_valve.yaml",
                                  base + ["master={type: hybrid, step: 1 ms, tolerance: %g, method: %s}" % (tol, method)])
        e = max(errors(arr, ref, FLUIDIC_SIGNALS).values()) if not err else float("inf")
        print(f"{method:6s} tol {tol:g}: wall {wall:.2f} s error {e:.3g} error/tol {e / tol:.3g} {err or ''}", flush=True)

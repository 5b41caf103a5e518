"""Set-up cost of the compiled step on the main job's block: generating the C (paid at every
master construction), a cache hit (generation + hash + dlopen) and a miss (gcc) into a fresh
cache folder.  python build_cost.py EMPTY_CACHE_DIR [with_G]  (with_G: the library the hybrid master now builds, with G, F exports and the step loop)"""
import json
import os
import sys
import time

os.environ["COSIM_CACHE_DIR"] = sys.argv[1]
from components.studies.benchmarks import SCEN  # noqa: E402
from cosim.masters.compiled_rodas import kernel_for, source  # noqa: E402
from cosim.run import prepare  # noqa: E402
from cosim.scenario import read_scenario  # noqa: E402

spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", ["components.camera.parameters.fidelity=ideal",
                                                        "master={type: hybrid, step: 50 ms, tolerance: 1e-3, method: Rodas, compiled_step: false}"])
c = prepare(spec)[3].block.compiled
extra = (c.G, c.Z) if sys.argv[2:] == ["with_G"] else ()
t0 = time.perf_counter()
src = source(c.F, c.J, c.Ft, *extra)
t_gen = time.perf_counter() - t0
t0 = time.perf_counter()
miss = kernel_for(c.F, c.J, c.Ft, *extra)
t_miss = time.perf_counter() - t0
t0 = time.perf_counter()
hit = kernel_for(c.F, c.J, c.Ft, *extra)
t_hit = time.perf_counter() - t0
print(json.dumps({"source_bytes": len(src), "generate_s": t_gen, "miss_s": t_miss, "gcc_wall_s": miss.compile_s,
                  "hit_s": t_hit, "load": os.getloadavg()[0], "variant": sys.argv[2:]}))

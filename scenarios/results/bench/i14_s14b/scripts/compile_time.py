"""gcc's time to build the main job's RODAS4 library (the hybrid master's kernel_for on the block's F, J,
F_t, G, Z) into an empty cache, and the source's size; the code on PYTHONPATH.
python compile_time.py"""
import json
import os
import tempfile

os.environ["COSIM_CACHE_DIR"] = tempfile.mkdtemp(prefix="cosim_cache_")
import cosim.masters.hybrid as H    # noqa: E402
from cosim.masters.compiled_rodas import source    # noqa: E402
from cosim.run import prepare    # noqa: E402
from cosim.scenario import read_scenario    # noqa: E402
from components.studies.benchmarks import SCEN    # noqa: E402

spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", ["duration=0.1 s", "components.camera.parameters.fidelity=ideal"])
system, refs, pruned, master = prepare(spec)
assert isinstance(master, H.HybridMaster)
c = master.block.compiled
k = master._kernel           # built by the master at set-up, into the empty cache
print(json.dumps({"code": os.environ.get("PYTHONPATH", "worktree"), "load": os.getloadavg()[0], "compile_s": k.compile_s,
                  "source_chars": len(source(c.F, c.J, c.Ft, c.G, c.Z))}))

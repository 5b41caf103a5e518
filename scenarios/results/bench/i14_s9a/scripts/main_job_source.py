"""Write the generated C (block F, J, F_t and the RODAS4 kernel) of the main job's block:
python main_job_source.py OUT.c"""
import sys
from pathlib import Path

from components.studies.benchmarks import SCEN
from cosim.masters.compiled_rodas import source
from cosim.run import prepare
from cosim.scenario import read_scenario

spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", ["components.camera.parameters.fidelity=ideal",
                                                        "master={type: hybrid, step: 50 ms, tolerance: 1e-3, method: Rodas, compiled_step: false}"])
c = prepare(spec)[3].block.compiled
Path(sys.argv[1]).write_text(source(c.F, c.J, c.Ft))
print(c.F.n_instructions(), c.J.n_instructions(), c.Ft.n_instructions(), c.F.sz_w(), c.J.sz_w())

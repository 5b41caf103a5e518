"""What the camera's exposure-midpoint event costs the main job (issue 14, session 13).

One main-job run per process (`cosim run scenarios/hold_and_ramp.yaml`, no plots), the camera as
it is (sampled at the exposure midpoint, its own event) or as before s13-a (sampled at the frame
instant, scenarios/results/envelope/camera_before_s13a.py), ``fidelity`` ideal or render; prints
one JSON line: variant, camera, simulation wall and CPU, master and solver steps, summary keys.
Usage (repository root):
    python scenarios/results/bench/i14_s13/camera_event_cost.py {midpoint,start} {ideal,render}
Run the variants in alternated order (start, midpoint, midpoint, start, ...).
"""
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "envelope"))

variant, fidelity = sys.argv[1], sys.argv[2]
if variant == "start":
    import camera_before_s13a
    camera_before_s13a.patch()

from cosim.run import run_scenario          # noqa: E402
from cosim.scenario import read_scenario    # noqa: E402

spec, raw = read_scenario("scenarios/hold_and_ramp.yaml", overrides=[f"components.camera.parameters.fidelity={fidelity}"])
out = Path(tempfile.mkdtemp()) / "run"
cpu = time.process_time()
outcome = run_scenario(spec, raw, out, progress=False, plots=False)
cpu = time.process_time() - cpu
s = outcome.summary
print(json.dumps(dict(variant=variant, camera=fidelity, load=os.getloadavg()[0], sim_wall_s=s.get("wall_time_s"),
                      run_cpu_s=cpu, master_steps=outcome.stats.get("steps"), solver_steps=outcome.stats.get("solver_steps"),
                      **{k: s.get(k) for k in ("capture_time_s", "levels_completed", "highest_strain_rate_held_per_s",
                                               "position_error_rms_um")})))

import sys, time, json
from pathlib import Path
from cosim.run import run_scenario
from cosim.scenario import read_scenario
import components.camera.camera as cc
scen = Path("/work/wt/i14/scenarios/hold_and_ramp.yaml")
spec, raw = read_scenario(scen, sys.argv[1:])
c0 = time.process_time()
out = run_scenario(spec, raw, progress=False, plots=False)
s = out.summary
print(json.dumps({"camera_module": cc.__file__, "cpu_s": time.process_time() - c0, "wall_time_s": s["wall_time_s"],
                  "device_time_s": s["device_time_s"], "capture": s.get("capture_time_s"), "rms": s.get("position_error_rms_um"),
                  "error": out.error}))

import sys, tempfile, time
import numpy as np
import cosim.run as R
from cosim.scenario import read_scenario
dur = sys.argv[1]
res = {}
for m in sys.argv[2:]:
    spec, raw = read_scenario("scenarios/hold_and_ramp.yaml", [f"duration={dur}", "components.camera.parameters.fidelity=ideal", m])
    o = R.run_scenario(spec, raw, tempfile.mkdtemp(prefix="cv_"), progress=False, plots=False)
    s = o.summary
    res[m] = o.arrays
    a = o.arrays
    print(m, f"wall {s['wall_time_s']:.2f}", s.get("capture_time_s"), s.get("loss_time_s"), s.get("position_error_rms_um"), o.stats.get("extra") if isinstance(o.stats, dict) else "", flush=True)
ref = res[sys.argv[2]]
for m, a in res.items():
    for k in ("transport.x", "valve_left.gap", "chip.p_centre", "chip.x_stagnation"):
        if len(a[k]) == len(ref[k]):
            print(m, k, "max diff vs first", np.abs(np.asarray(a[k]) - np.asarray(ref[k])).max(), "range", np.ptp(ref[k]))

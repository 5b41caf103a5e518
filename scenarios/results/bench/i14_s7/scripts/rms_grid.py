"""Is the larger summary position_error_rms_um of the events-only default a grid artefact?
hold_and_ramp 12 s, ideal camera: the summary's RMS of transport.x while held is a plain mean
over the recorded samples; recorded per event (frames, DAC latches, ...) the samples cluster at
those instants.  Prints the summary's value and the time-weighted RMS (trapezoid over t) for the
events-only default and the 2 ms co-simulated master (recorded every 2 ms)."""
import json

import numpy as np

from components.control.supervisor import Phase
from components.studies.benchmarks import SCEN, run

base = ["duration=12 s", "components.camera.parameters.fidelity=ideal"]
for name, master in (("events_only_default", "master={type: hybrid, step: 50 ms, tolerance: 1e-3, jit: true}"),
                     ("cosim_2ms", "master={type: hybrid, step: 2 ms, tolerance: 1e-3, jit: true, "
                                   "co_simulate: [transport, cell]}")):
    _, a, err, o = run(SCEN / "hold_and_ramp.yaml", base + [master])
    t, x = np.asarray(a["time"]), np.asarray(a["transport.x"])
    ph, lost = np.asarray(a["controller.phase"]), np.asarray(a["controller.lost"])
    held = (ph >= Phase.HOLD) & (ph <= Phase.DONE) & (lost < 0.5)
    th, xh = t[held], x[held]
    weighted = np.sqrt(np.trapezoid(xh ** 2, th) / (th[-1] - th[0])) * 1e6
    print(json.dumps({"run": name, "samples_held": int(held.sum()),
                      "summary_position_error_rms_um": o.summary["position_error_rms_um"],
                      "time_weighted_rms_um": float(weighted)}), flush=True)

# the reference's own x sampled at the events-only run's instants: is the difference the sampling?
from components.studies.benchmarks import HR_REFERENCE  # noqa: E402

_, ref, _, o_ref = run(SCEN / "hold_and_ramp.yaml", base + [HR_REFERENCE])
_, new, _, _ = run(SCEN / "hold_and_ramp.yaml", base + ["master={type: hybrid, step: 50 ms, tolerance: 1e-3, jit: true}"])
t = np.asarray(new["time"])
held = ((np.asarray(new["controller.phase"]) >= Phase.HOLD) & (np.asarray(new["controller.phase"]) <= Phase.DONE)
        & (np.asarray(new["controller.lost"]) < 0.5))
x_ref_at_events = np.interp(t[held], ref["time"], ref["transport.x"])
print(json.dumps({"reference_summary_rms_um": o_ref.summary["position_error_rms_um"],
                  "reference_x_at_the_events_only_instants_rms_um": float(np.sqrt(np.mean(x_ref_at_events ** 2)) * 1e6),
                  "events_only_x_rms_um": float(np.sqrt(np.mean(np.asarray(new["transport.x"])[held] ** 2)) * 1e6)}),
      flush=True)

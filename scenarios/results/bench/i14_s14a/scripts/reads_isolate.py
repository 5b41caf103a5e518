"""Why the sample reads move the main job's cell path by as much as two references differ: the
valves' quantising DACs (isolated, one change at a time).  The hybrid master with the midpoint as
an event and as a read, at TOLERANCE, with the main job's quantising DACs and with ideal DACs
(``ideal_dac``, no quantisation of the command; scenarios/results/tubing_split.md found the same
mechanism for the tubing split); per pair the cell's |(x, y)_reads - (x, y)_events| at the frames
(k / 60 s, recorded by both) before capture and after it, and the largest command difference.
Prints one JSON line.  python reads_isolate.py TOLERANCE [SEED]"""
import json
import os
import sys

import numpy as np

from components.studies.benchmarks import SCEN, run

tol = sys.argv[1]
seed = sys.argv[2] if len(sys.argv) > 2 else "2"
DAC = [f"components.{v}.parameters.ideal_dac=true" for v in ("valve_left", "valve_right")]
out = {"tolerance": tol, "seed": seed, "load": os.getloadavg()[0]}
for label, extra in (("quantising_dac", []), ("ideal_dac", DAC)):
    arrs = {}
    for reads in ("false", "true"):
        _, arr, err, o = run(SCEN / "hold_and_ramp.yaml", [
            "components.camera.parameters.fidelity=ideal", f"components.camera.parameters.seed={seed}",
            f"master={{type: hybrid, step: 50 ms, tolerance: {tol}, jit: true, method: Rodas, sample_reads: {reads}}}", *extra])
        assert not err, err
        arrs[reads] = (arr, o.summary.get("capture_time_s"))
    (a, cap), (b, _) = arrs["false"], arrs["true"]
    ka, kb = (np.round(np.asarray(x["time"]) * 60, 6) for x in (a, b))
    common = np.intersect1d(ka[ka == np.round(ka)], kb[kb == np.round(kb)])
    ia, ib = np.searchsorted(ka, common), np.searchsorted(kb, common)
    d = np.hypot(*(np.asarray(a[s], float)[ia] - np.asarray(b[s], float)[ib] for s in ("transport.x", "transport.y")))
    dc = np.abs(np.asarray(a["controller.command_left"], float)[ia] - np.asarray(b["controller.command_left"], float)[ib])
    t = common / 60
    before, after = t < cap, t >= cap
    out[label] = {"capture_s": cap, "max_um_before_capture": float(d[before].max()) * 1e6,
                  "rms_um_after_capture": float(np.sqrt(np.mean(d[after] ** 2))) * 1e6,
                  "max_um_after_capture": float(d[after].max()) * 1e6, "max_command_diff_V": float(dc.max()),
                  "first_command_diff_s": float(t[np.argmax(dc > 0)]) if np.any(dc > 0) else None}
print(json.dumps(out))

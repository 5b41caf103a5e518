"""Whether the sample reads change the main job's accuracy, one change at a time: the hybrid master
at the main job's tolerance (1e-3) and the bench's reference (hybrid, 1 ms, 1e-6), each with the
camera's exposure midpoint as an event (``sample_reads: false``, the code before s14-a: arrays
sha256-identical) and as a sample read, all four in this process; the cell trajectory of each
1e-3 run against each reference (benchmarks.trajectory_error: at the run's own recorded instants),
and at the instants every run records (the frames k / 60 s: the same instants for both variants),
and reference against reference.  Prints one JSON line.
python reads_accuracy.py CAMERA SEED"""
import json
import os
import sys

import numpy as np

from components.studies.benchmarks import HR_REFERENCE, SCEN, run, trajectory_error

camera, seed = sys.argv[1], sys.argv[2]
hybrid = "master={type: hybrid, step: 50 ms, tolerance: 1e-3, jit: true, method: Rodas, sample_reads: %s}"
reference = HR_REFERENCE[:-1] + ", sample_reads: %s}"
arrays, out = {}, {"camera": camera, "seed": seed, "load": os.getloadavg()[0]}
for name, master in (("ref_events", reference % "false"), ("ref_reads", reference % "true"),
                     ("events", hybrid % "false"), ("reads", hybrid % "true")):
    _, arr, err, o = run(SCEN / "hold_and_ramp.yaml", [f"components.camera.parameters.fidelity={camera}",
                                                      f"components.camera.parameters.seed={seed}", master])
    assert not err, err
    arrays[name] = arr
    out[name] = {"master_steps": o.stats["steps"], "sample_reads": o.stats.get("sample_reads"),
                 "capture_time_s": o.summary.get("capture_time_s"), "position_error_rms_um": o.summary.get("position_error_rms_um")}


def at_frames(a, b):
    """RMS of |(x, y)_a - (x, y)_b| (um) at the frame instants k / 60 s recorded by both."""
    ka, kb = (np.round(np.asarray(x["time"]) * 60, 6) for x in (a, b))
    common = np.intersect1d(ka[ka == np.round(ka)], kb[kb == np.round(kb)])
    ia, ib = np.searchsorted(ka, common), np.searchsorted(kb, common)
    d2 = sum((np.asarray(a[s], float)[ia] - np.asarray(b[s], float)[ib]) ** 2 for s in ("transport.x", "transport.y"))
    return float(np.sqrt(np.mean(d2))) * 1e6, int(len(common))


for run_name in ("events", "reads"):
    for ref_name in ("ref_events", "ref_reads"):
        rms_frames, n = at_frames(arrays[run_name], arrays[ref_name])
        out[f"{run_name}_vs_{ref_name}"] = {**trajectory_error(arrays[run_name], arrays[ref_name]),
                                            "at_frames_um": rms_frames, "frames": n}
out["ref_reads_vs_ref_events_at_frames_um"] = at_frames(arrays["ref_reads"], arrays["ref_events"])[0]
out["reads_vs_events_at_frames_um"] = at_frames(arrays["reads"], arrays["events"])[0]
print(json.dumps(out))

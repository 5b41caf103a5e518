"""Runner of the s13-a single device runs (issue 16, the 60 fps row): s13a_probe.py per spec, one JSON
line per run appended to OUT_JSONL with the spec, the load at the end, the run's CPU (children's
user + sys) and wall time, and the probe's record.
Usage (repository root): python scenarios/results/envelope/s13a_runs.py OUT_JSONL NAME:E:F[:arg,...] ...
each run being
    python scenarios/results/envelope/s13a_probe.py E F /tmp/s13a/NAME [args]
(args comma-separated: probe options such as --iso=camera_start or --excite=0.005, and key=value
overrides such as components.camera.parameters.seed=5)."""
import json
import os
import resource
import subprocess
import sys
import time

out = sys.argv[1]
for spec in sys.argv[2:]:
    name, e, f, *rest = spec.split(":")
    args = rest[0].split(",") if rest and rest[0] else []
    cmd = [sys.executable, "scenarios/results/envelope/s13a_probe.py", e, f, f"/tmp/s13a/{name}", *args]
    c0, t0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    try:
        result = json.loads(p.stdout.strip().splitlines()[-1])
    except (json.JSONDecodeError, IndexError):
        result = dict(status="error", stderr=p.stderr[-400:])
    rec = dict(name=name, e=float(e), factor=float(f), args=args, load=" ".join(f"{v:.2f}" for v in os.getloadavg()),
               cpu_s=round(c1.ru_utime + c1.ru_stime - c0.ru_utime - c0.ru_stime, 2), wall_s=round(time.time() - t0, 2),
               result=result)
    with open(out, "a") as fh:
        fh.write(json.dumps(rec, default=str) + "\n")
    o = result.get("outputs", {}) if isinstance(result, dict) else {}
    print(name, e, f, o.get("status"), o.get("position_error_rms_um"), o.get("status_reason"), rec["wall_s"], flush=True)

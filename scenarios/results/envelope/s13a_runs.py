"""Runner of the s13-a single device runs (issue 16, the 60 fps row): s13a_probe.py per spec, one JSON
line per run appended to OUT_JSONL with the spec, the load at the end, the run's CPU (children's
user + sys) and wall time, and the probe's record.
Usage (repository root): python scenarios/results/envelope/s13a_runs.py OUT_JSONL NAME:E:F[:arg,...] ...
each run being
    python scenarios/results/envelope/s13a_probe.py E F /tmp/s13a/NAME [args]
(args comma-separated: probe options such as --iso=camera_start or --excite=0.005, and key=value
overrides such as components.camera.parameters.seed=5)."""
import sys

from s12d_runs import run_specs       # this folder (the script's own)

run_specs(sys.argv[1], sys.argv[2:], lambda name, e, f, args: [
    sys.executable, "scenarios/results/envelope/s13a_probe.py", e, f, f"/tmp/s13a/{name}", *args])

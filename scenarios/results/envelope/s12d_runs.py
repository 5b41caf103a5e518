"""Runner of the s12-d and s12-e single device runs (issue 16, the 60 fps row): one_run.py per spec,
one JSON line per run appended to OUT_JSONL with the spec, the load at the end, the run's CPU
(children's user + sys) and wall time, and run_point's record.
Usage (repository root): python scenarios/results/envelope/s12d_runs.py OUT_JSONL NAME:E:F[:override,...] ...
each run being (PREFIX: s12e for an OUT_JSONL named s12e_*, else s12d)
    python scenarios/results/envelope/one_run.py 60 E F /tmp/PREFIX/NAME --law scheduled [overrides]
(overrides comma-separated key=value, e.g. components.camera.parameters.seed=5 or
components.controller.parameters.tuning=scenarios/results/envelope/s12d_tuned_n24.yaml)."""
import json
import os
import resource
import subprocess
import sys
import time


def run_specs(out: str, specs: list[str], command) -> None:
    """Each spec NAME:E:F[:arg,...] run as ``command(name, e, f, args)`` (an argv), its record
    appended to ``out`` as one JSON line and a summary line printed."""
    for spec in specs:
        name, e, f, *rest = spec.split(":")
        args = rest[0].split(",") if rest and rest[0] else []
        c0, t0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.time()
        p = subprocess.run(command(name, e, f, args), capture_output=True, text=True)
        c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        try:
            result = json.loads(p.stdout.strip().splitlines()[-1])
        except (json.JSONDecodeError, IndexError):
            result = dict(status="error", stderr=p.stderr[-400:])
        rec = dict(name=name, e=float(e), factor=float(f), args=args, load=" ".join(f"{v:.2f}" for v in os.getloadavg()),
                   cpu_s=round(c1.ru_utime + c1.ru_stime - c0.ru_utime - c0.ru_stime, 2),
                   wall_s=round(time.time() - t0, 2), result=result)
        with open(out, "a") as fh:
            fh.write(json.dumps(rec, default=str) + "\n")
        o = result.get("outputs", {}) if isinstance(result, dict) else {}
        print(name, e, f, o.get("status"), o.get("position_error_rms_um"), o.get("status_reason"), rec["wall_s"], flush=True)


if __name__ == "__main__":
    out = sys.argv[1]
    prefix = "s12e" if os.path.basename(out).startswith("s12e_") else "s12d"
    run_specs(out, sys.argv[2:], lambda name, e, f, over: [
        sys.executable, "scenarios/results/envelope/one_run.py", "60", e, f, f"/tmp/{prefix}/{name}", "--law",
        "scheduled", *over])

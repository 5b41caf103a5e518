"""Usage (repository root): python scenarios/results/envelope/s8_collect.py LOG_DIR

Issue 16, session 8: the one_run.py runs of the +-30 % rows at 500 / 1000 fps (LOG_DIR/NAME.log
holds the JSON line one_run.py prints; RUN_DIR = LOG_DIR/NAME), gathered with their commands
into scenarios/results/envelope/s8_runs.json, and per frame rate into a round file
s8_FPSfps_runs.json in `cosim envelope`'s format (a point per test e with the gain cases run
there, held only if every case of 1.0 / 0.7 / 1.3 ran and held) for merge_rounds.py.  The
0.7 case runs first at each e (it sets these rows); the others only where it held.  Runs
with ``--true-e`` (the controller fed the chip's true e) isolate the online estimate and are
not points; ``half_*`` runs (nominal gain at half the row) give the row's RMS at half the envelope."""
import json
import sys
from pathlib import Path

from components.control.envelope import OUTPUTS

OR = "python scenarios/results/envelope/one_run.py"
RUNS = {   # name: (fps, e, gain factor, extra arguments)
    "f07_500_164": (500, 164, 0.7, "--capture-eT 0.1"),
    "f07_500_181": (500, 181, 0.7, "--capture-eT 0.1"),
    "f10_500_164": (500, 164, 1.0, "--capture-eT 0.1"),
    "f13_500_164": (500, 164, 1.3, "--capture-eT 0.1"),
    "f10_500_181": (500, 181, 1.0, "--capture-eT 0.1"),
    "f13_500_181": (500, 181, 1.3, "--capture-eT 0.1"),
    "f07_1000_323": (1000, 323, 0.7, "--capture-eT 0.1"),
    "f07_1000_386": (1000, 386, 0.7, "--capture-eT 0.1"),
    "f10_1000_323": (1000, 323, 1.0, "--capture-eT 0.1"),
    "f13_1000_323": (1000, 323, 1.3, "--capture-eT 0.1"),
    "f10_1000_386": (1000, 386, 1.0, "--capture-eT 0.1"),
    "f13_1000_386": (1000, 386, 1.3, "--capture-eT 0.1"),
    "f07_500_181_true_e": (500, 181, 0.7, "--capture-eT 0.1 --true-e"),     # isolating: not a point
    "f07_1000_386_true_e": (1000, 386, 0.7, "--capture-eT 0.1 --true-e"),
    "half_500_82": (500, 82, 1.0, "--capture-eT 0.1"),             # half the row: its RMS, not a point
    "half_1000_161.5": (1000, 161.5, 1.0, "--capture-eT 0.1"),
}
logs = Path(sys.argv[1])
runs, rounds, halves = {}, {}, {}
for name, (fps, e, f, extra) in RUNS.items():
    log = logs / f"{name}.log"
    lines = [ln for ln in log.read_text().splitlines() if ln.startswith("{")] if log.is_file() else []
    if not lines:
        continue
    rec = json.loads(lines[-1].replace("NaN", "null"))
    runs[name] = {"command": f"{OR} {fps} {e} {f} RUN_DIR {extra}", **rec}
    out = rec.get("outputs", {})
    if "--true-e" in extra:
        continue
    if name.startswith("half_"):
        halves[fps] = out.get("position_error_rms_um") if out.get("status") == "completed_ramp" else None
        continue
    point = rounds.setdefault(fps, {}).setdefault(e, [])
    point.append(dict(gain_factor=f, **{k: out.get(k) for k in OUTPUTS}, run_status=rec.get("status"),
                      reason=rec.get("reason", "")))
Path("scenarios/results/envelope/s8_runs.json").write_text(json.dumps(runs, indent=1) + "\n")
for fps, pts in rounds.items():
    points = []
    for e, cases in sorted(pts.items()):
        cases.sort(key=lambda c: {1.0: 0, 0.7: 1, 1.3: 2}[c["gain_factor"]])
        ok = lambda c: c["run_status"] == "ok" and c["status"] == "completed_ramp" and (c["levels_completed"] or 0) >= 3
        held = len(cases) == 3 and all(ok(c) for c in cases)
        points.append(dict(e_per_s=float(e), held=held, cases=cases))
    entry = dict(e_max_per_s=None, bracket_per_s=[None, None], e_max_nominal_gain_per_s=None, measured_e_per_s=None,
                 rms_um=None, rms_half_um=halves.get(fps), points=points)
    rnd = dict(scenario="scenarios/hold_and_ramp.yaml", hold_s=5.0, steps=3, gain_factors=[1.0, 0.7, 1.3],
               camera="render", fps={f"{fps:g}": dict(laws={"lqg": entry}, law="lqg")})
    Path(f"scenarios/results/envelope/s8_{fps}fps_runs.json").write_text(json.dumps(rnd, indent=1) + "\n")
print(f"{len(runs)} runs:", ", ".join(runs))

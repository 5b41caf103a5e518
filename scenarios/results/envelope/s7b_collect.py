"""Usage (repository root): python scenarios/results/envelope/s7b_collect.py LOG_DIR

Issue 16 part B: gathers the one_run.py summaries of this session (LOG_DIR/NAME.log, the JSON
line one_run.py prints) with the command of each into scenarios/results/envelope/s7b_runs.json;
the commands are the RUNS table below (run from the repository root, RUN_DIR = LOG_DIR/NAME;
the runs at the then main job's 2 ms master state it, as the envelope set 0.25 ms above 60 fps)."""
import json
import sys
from pathlib import Path

OR = "python scenarios/results/envelope/one_run.py"
RUNS = {
    "base1000": f"{OR} 1000 600 1.0 RUN_DIR --capture-eT 0.1 --steps 5 'master.step=2 ms'",
    "ideal1000": f"{OR} 1000 600 1.0 RUN_DIR --capture-eT 0.1 --steps 5 'master.step=2 ms' components.camera.parameters.fidelity=ideal",
    "g145_1000": f"{OR} 1000 600 1.45 RUN_DIR --capture-eT 0.1 --steps 5 'master.step=2 ms'",
    "step05_1000": f"{OR} 1000 600 1.0 RUN_DIR --capture-eT 0.1 --steps 5 'master.step=0.5 ms'",
    "step025_1000": f"{OR} 1000 600 1.0 RUN_DIR --capture-eT 0.1 --steps 5 'master.step=0.25 ms'",
    "step01_1000": f"{OR} 1000 600 1.0 RUN_DIR --capture-eT 0.1 --steps 5 'master.step=0.1 ms'",
    "f07_1000": f"{OR} 1000 600 0.7 RUN_DIR --capture-eT 0.1 --steps 5 'master.step=0.25 ms'",
    "f13_1000": f"{OR} 1000 600 1.3 RUN_DIR --capture-eT 0.1 --steps 5 'master.step=0.25 ms'",
    "f07_1000_240": f"{OR} 1000 240 0.7 RUN_DIR --capture-eT 0.1 'master.step=0.25 ms'",
    "f07_1000_270": f"{OR} 1000 270 0.7 RUN_DIR --capture-eT 0.1 'master.step=0.25 ms'",
    "f10_1000_240": f"{OR} 1000 240 1.0 RUN_DIR --capture-eT 0.1 'master.step=0.25 ms'",
    "f13_1000_240": f"{OR} 1000 240 1.3 RUN_DIR --capture-eT 0.1 'master.step=0.25 ms'",
    "s500_350": f"{OR} 500 350 1.0 RUN_DIR --capture-eT 0.1 'master.step=0.25 ms'",
    "s500_350_g125": f"{OR} 500 350 1.25 RUN_DIR --capture-eT 0.1 'master.step=0.25 ms'",
    "s500_265": f"{OR} 500 265 1.0 RUN_DIR --capture-eT 0.1 'master.step=0.25 ms'",
    "s500_265_f07": f"{OR} 500 265 0.7 RUN_DIR --capture-eT 0.1 'master.step=0.25 ms'",
    "s500_110_f07": f"{OR} 500 110 0.7 RUN_DIR --capture-eT 0.1 'master.step=0.25 ms'",
    "s500_110": f"{OR} 500 110 1.0 RUN_DIR --capture-eT 0.1 'master.step=0.25 ms'",
    "s500_110_f13": f"{OR} 500 110 1.3 RUN_DIR --capture-eT 0.1 'master.step=0.25 ms'",
    "s500_150_f07": f"{OR} 500 150 0.7 RUN_DIR --capture-eT 0.1 'master.step=0.25 ms'",
    "s500_150_f07_1step": f"{OR} 500 150 0.7 RUN_DIR --capture-eT 0.1 --steps 1 'master.step=0.25 ms'",
}
logs = Path(sys.argv[1])
out = {}
for name, cmd in RUNS.items():
    f = logs / f"{name}.log"
    lines = [ln for ln in f.read_text().splitlines() if ln.startswith("{")] if f.is_file() else []
    if lines:
        out[name] = {"command": cmd, **json.loads(lines[-1].replace("NaN", "null"))}
Path("scenarios/results/envelope/s7b_runs.json").write_text(json.dumps(out, indent=1) + "\n")
print(f"{len(out)} runs:", ", ".join(out))

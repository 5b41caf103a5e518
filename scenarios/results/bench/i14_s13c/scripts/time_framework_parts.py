"""(i14_s11a/scripts/time_framework_parts.py with the s13-c pieces: CompiledRodas.run_events, the C
event loop, timed as the solver; _block_events (its Python: the table, the rows' loads, checks and
records), load_states, the event checks; and the block-event steps counted.)
The main job's framework CPU split into its parts without a profiler (as
i14_s10a/scripts/time_parts.py, exclusive process_time around each call): besides the solver,
indicators, camera and controller, the master's own pieces per event: the finite check, the
oscillation watch, the recorder (and progress), the block's loads, the time-event
re-initialisation, the solver restarts (_start), propose (next-event table), the discrete event
mode (_events, without the component steps), _settle and the outside refresh.  "rest" is the
simulation CPU not in any timed part.  python time_framework_parts.py DURATION CAMERA [ROUNDS];
the code measured is the one on PYTHONPATH (i14_s9b/scripts/snapshot.sh) or the installed one."""
import json
import os
import sys
import time

import cosim.masters.base as MB
import cosim.masters.block as B
import cosim.masters.block_casadi as BC
import cosim.masters.event_checks as EC
import cosim.masters.compiled_rodas as CR
import cosim.masters.hybrid as H
import cosim.results as RS
import cosim.system as S
from components.camera.camera import Camera
from components.control.controller import TrackerController
from cosim.run import run_scenario
from cosim.scenario import read_scenario
from components.studies.benchmarks import SCEN

dur, camera = sys.argv[1], sys.argv[2]
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 1
acc, stack = {}, []


def timed(cls, name, part):
    f = getattr(cls, name)
    clock = time.process_time

    def wrapper(*a, **k):
        c0 = clock()
        stack.append(0.0)
        try:
            return f(*a, **k)
        finally:
            inner = stack.pop()
            dt = clock() - c0
            acc[part] = acc.get(part, 0.0) + dt - inner
            if stack:
                stack[-1] += dt
    setattr(cls, name, wrapper)


timed(CR.CompiledRodas, "run", "solver")
if hasattr(CR.CompiledRodas, "run_events"):
    timed(CR.CompiledRodas, "run_events", "solver")
    timed(H.HybridMaster, "_block_events", "fw_block_events")
    timed(H.HybridMaster, "_table", "fw_table")
    timed(BC.CompiledBlock, "load_states", "fw_load_states")
timed(EC.EventChecks, "__call__", "fw_event_checks")
timed(B.ContinuousBlock, "indicators", "indicators")
timed(Camera, "_do_step", "camera")
timed(TrackerController, "sample", "controller")
timed(S.System, "check_finite", "fw_check_finite")
timed(MB.OscillationWatch, "check", "fw_oscillation_watch")
timed(RS.Recorder, "__call__", "fw_recorder")
timed(B.ContinuousBlock, "load", "fw_block_load")
timed(B.ContinuousBlock, "_reinitialise", "fw_reinitialise")
timed(B.ContinuousBlock, "latch", "fw_latch")
timed(H.HybridMaster, "_start", "fw_start")
timed(H.HybridMaster, "propose", "fw_propose")
timed(H.HybridMaster, "_events", "fw_events")
timed(H.HybridMaster, "_settle", "fw_settle")
timed(H.HybridMaster, "_integrate", "fw_integrate")
timed(H.HybridMaster, "_root", "fw_root")
timed(H.HybridMaster, "_advance", "fw_advance")
for r in range(rounds):
    acc.clear()
    spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
    out = run_scenario(spec, raw, progress=False, plots=False)
    st = out.stats
    steps, cpu = st["steps"], st["cpu_time_s"]
    parts = dict(acc)
    parts["rest"] = cpu - sum(acc.values())
    fw = sum(v for k, v in parts.items() if k.startswith("fw_") or k == "rest")
    print(json.dumps({"code": os.environ.get("PYTHONPATH", "worktree"), "round": r, "load": os.getloadavg()[0],
                      "sim_cpu_s": cpu, "master_steps": steps, "block_event_steps": st.get("block_event_steps"), "framework_us_per_event": round(1e6 * fw / steps, 1),
                      "per_event_us": {k: round(1e6 * v / steps, 1) for k, v in sorted(parts.items())}}), flush=True)

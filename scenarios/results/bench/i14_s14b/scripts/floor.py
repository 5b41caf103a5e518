"""The solver's floor on the main job: the co-integrated block alone, driven by what a main-job run
gave it, with no controller, camera or framework cost.

One main-job run (hold_and_ramp, its own 16 s, ideal camera, camera seed 2, the VARIANT below, one
change each) records every call into the block's compiled RODAS4 library (``CompiledRodas.run_events``:
the master's steps between two outside events, with the held commands, the outside components'
next-event table and the pumps' level counters as data; ``CompiledRodas.run``; ``rodas_step`` through
``_step_impl``) with all its inputs: the solver's state (t, y, F, h, rejection flag, tolerances),
the outside vector P (the controller's commands as latched, the camera's nothing), the event
table and the states' scales.  Then every call is replayed from its recorded inputs, timing only
the C call (process CPU time): at the run's tolerance this is the run's own solver work (the same
steps, checked), at tolerance 1e-2 each call starts from the state the 1e-3 run had there (the
events' instants and the commands fixed; drift reset at each outside event).
python floor.py VARIANT [ROUNDS] > OUT.jsonl,  VARIANT: base | pumps_mean | dac_continuous |
camera_frame_start | tol_1e-2 (the whole run at 1e-2) | all_three (pumps mean, DAC continuous,
frame-start camera together)"""
import json
import os
import sys
import time
from pathlib import Path

variant = sys.argv[1]
rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 3
if variant in ("camera_frame_start", "all_three"):      # the camera before s13-a: sampled at the frame instant, no midpoint event
    sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "envelope"))
    import camera_before_s13a
    camera_before_s13a.patch()

import cosim.masters.compiled_events as ce    # noqa: E402
from cosim.masters.compiled_rodas import CompiledRodas    # noqa: E402
from cosim.run import run_scenario    # noqa: E402
from cosim.scenario import read_scenario    # noqa: E402
from components.studies.benchmarks import SCEN    # noqa: E402

OVERRIDES = {"base": [], "camera_frame_start": [], "tol_1e-2": ["master.tolerance=1e-2"],
             "pumps_mean": ["components.pump_main.parameters.fidelity=mean", "components.pump_cell.parameters.fidelity=mean"],
             "dac_continuous": ["components.valve_left.parameters.dac_update_rate=0 Hz", "components.valve_right.parameters.dac_update_rate=0 Hz"]}
OVERRIDES["all_three"] = OVERRIDES["pumps_mean"] + OVERRIDES["dac_continuous"]     # and the frame-start camera
calls, kept = [], {}


def state(s):
    return dict(t=s.t, t_bound=s.t_bound, h_abs=s.h_abs, rejected=s._rejected, y=s.y.copy(), f=s.f.copy(),
                io=s._io.copy(), atol=s._atol.copy(), p=s._p.copy())


run_events, run, step_impl = CompiledRodas.run_events, CompiledRodas.run, CompiledRodas._step_impl


def rec_run_events(self, ev, scale, rows, z, X=None):
    kept["solver"], kept["rows"] = self, rows
    calls.append(("events", state(self), dict(ev=ev.copy(), scale=scale.copy(), z=z.copy(), X=None if X is None else X.copy())))
    return run_events(self, ev, scale, rows, z, X)


def rec_run(self, z, max_steps):
    kept["solver"] = self
    calls.append(("run", state(self), dict(z=z.copy(), max_steps=max_steps)))
    return run(self, z, max_steps)


def rec_step_impl(self):
    kept["solver"] = self
    calls.append(("step", state(self), {}))
    return step_impl(self)


CompiledRodas.run_events, CompiledRodas.run, CompiledRodas._step_impl = rec_run_events, rec_run, rec_step_impl
over = ["components.camera.parameters.fidelity=ideal", "components.camera.parameters.seed=2"] + OVERRIDES[variant]
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", over)
load0 = os.getloadavg()[0]
out = run_scenario(spec, raw, progress=False, plots=False)
st = out.stats
CompiledRodas.run_events, CompiledRodas.run, CompiledRodas._step_impl = run_events, run, step_impl


def replay(s, rows, rtol_factor):
    """Every recorded call from its inputs; (C CPU s, steps, F evaluations, Jacobians)."""
    cpu, steps, nfev, njev = 0, 0, 0, 0
    clock = time.process_time_ns
    for kind, stt, a in calls:
        s._io[:] = stt["io"]
        s._atol[:] = stt["atol"] * rtol_factor
        s._io[4] *= rtol_factor
        s._p[:] = stt["p"]
        if kind == "events":
            ev, scale = a["ev"].copy(), a["scale"].copy()
            ev[ce.EV_RTOL] *= rtol_factor
            if a["X"] is None:
                s._ry[:], s._rf[:] = stt["y"], stt["f"]
                s._io[0], s._io[1], s._io[2], s._io[3] = stt["t"], stt["t_bound"], stt["h_abs"], stt["rejected"]
            else:
                s._ry[:] = a["X"]
            s.z[:] = a["z"]
            c0 = clock()
            s._events(*s._run_args[:-1], ev.ctypes.data, scale.ctypes.data, rows.ctypes.data)
            cpu += clock() - c0
            steps += int(ev[ce.EV_SOLVER_STEPS]) - int(a["ev"][ce.EV_SOLVER_STEPS])
            nfev, njev = nfev + int(ev[ce.EV_NFEV]), njev + int(ev[ce.EV_NJEV])
        elif kind == "run":
            s._ry[:], s._rf[:] = stt["y"], stt["f"]
            s.z[:] = a["z"]
            io = s._io
            io[0], io[1], io[2], io[3], io[10] = stt["t"], stt["t_bound"], stt["h_abs"], stt["rejected"], a["max_steps"]
            c0 = clock()
            s._run(*s._run_args)
            cpu += clock() - c0
            steps, nfev, njev = steps + int(io[12]), nfev + int(io[13]), njev + int(io[14])
        else:
            s._y[:], s._f0[:] = stt["y"], stt["f"]
            io = s._io
            io[0], io[1], io[2], io[3] = stt["t"], stt["t_bound"], stt["h_abs"], stt["rejected"]
            c0 = clock()
            code = s._fn(*s._args)
            cpu += clock() - c0
            steps, nfev, njev = steps + (code == 0), nfev + int(io[8]), njev + int(io[9])
    return cpu * 1e-9, steps, nfev, njev


assert len({id(c[1]) for c in calls}) == len(calls)
s, plan_rows = kept["solver"], kept.get("rows")      # the run's solver (one block, one solver object) and rows buffer
kinds = {k: sum(1 for c in calls if c[0] == k) for k in ("events", "run", "step")}
run_tol = 1e-2 if variant == "tol_1e-2" else 1e-3
res = {"variant": variant, "overrides": OVERRIDES[variant], "load": load0, "sim_cpu_s": st["cpu_time_s"],
       "sim_wall_s": out.summary["wall_time_s"], "master_steps": st["steps"], "solver_steps": st.get("solver_steps"),
       "calls": kinds, "run_tolerance": run_tol,
       "summary": {k: out.summary.get(k) for k in ("capture_time_s", "levels_completed", "highest_strain_rate_held_per_s",
                                                    "strain_rate_estimate_error_rel", "position_error_rms_um")}}
for tol in sorted({run_tol, 1e-2}):
    best = None
    for _ in range(rounds):
        r = replay(s, plan_rows, tol / run_tol)
        best = r if best is None or r[0] < best[0] else best
    res[f"floor_{tol:g}"] = {"solver_cpu_s": best[0], "steps": best[1], "nfev": best[2], "njev": best[3],
                             "us_per_step": 1e6 * best[0] / max(best[1], 1),
                             "realtime_x": 16.0 / best[0]}
res["load_end"] = os.getloadavg()[0]
print(json.dumps(res), flush=True)

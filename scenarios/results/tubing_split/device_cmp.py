"""Split (STRETCHER: PiTubing + PressureFedChip) against lumped (LUMPED_STRETCHER: ChipNetwork with
include_tubing) main job, hybrid master: signals against each variant's 1e-6 reference, the
split-lumped difference, and the wall-time ratio interleaved in this process.

Run from the repository root: python scenarios/results/tubing_split/device_cmp.py "6 s" 4
"""
import re
import sys
import tempfile
from pathlib import Path

import numpy as np

from cosim.run import run_scenario
from cosim.scenario import read_scenario

DUR = sys.argv[1] if len(sys.argv) > 1 else "4 s"
REPS = int(sys.argv[2]) if len(sys.argv) > 2 else 2
text = Path("scenarios/hold_and_ramp.yaml").read_text()
lumped = text.replace("assembly: components.device:STRETCHER", "assembly: components.device:LUMPED_STRETCHER")
lumped = re.sub(r",\s*tubing_main\.volume_stored[^\]]*\]", "]", lumped)
LUMPED = Path(tempfile.mkdtemp(prefix="tubing_split_")) / "hold_and_ramp_lumped.yaml"
LUMPED.write_text(lumped)
FILES = {"split": "scenarios/hold_and_ramp.yaml", "lumped": LUMPED}
SIG = ["chip.p_inlet", "chip.p_centre", "chip.p_valve_left", "chip.strain_rate", "chip.x_stagnation",
       "transport.x", "transport.y"]

def run(variant, tol):
    spec, raw = read_scenario(FILES[variant], [f"duration={DUR}", "components.camera.parameters.fidelity=ideal",
                                               f"master={{type: hybrid, step: 50 ms, tolerance: {tol}}}"])
    out = run_scenario(spec, raw, progress=False, plots=False)
    return out.arrays, out.summary

def diff(a, ref, s):
    t = np.asarray(a["time"]); v = np.asarray(a[s], float)
    r = np.interp(t, np.asarray(ref["time"]), np.asarray(ref[s], float))
    return float(np.sqrt(np.mean((v - r) ** 2))), float(np.sqrt(np.mean(r ** 2)))

refs = {v: run(v, 1e-6) for v in ("split", "lumped")}
walls = {"split": [], "lumped": []}
runs = {}
for k in range(REPS):
    for v in ("split", "lumped") if k % 2 == 0 else ("lumped", "split"):
        a, summ = run(v, 1e-3)
        walls[v].append(summ["wall_time_s"]); runs[v] = (a, summ)
print(f"duration {DUR}")
print("wall_time_s (simulation) interleaved:", {v: [round(w, 2) for w in ws] for v, ws in walls.items()})
print("ratio split/lumped (sum):", sum(walls["split"]) / sum(walls["lumped"]))
print("ref wall:", {v: round(refs[v][1]["wall_time_s"], 2) for v in refs})
for s in SIG:
    rows = []
    for name, (a, ref) in {"split 1e-3 vs split ref": (runs["split"][0], refs["split"][0]),
                           "lumped 1e-3 vs lumped ref": (runs["lumped"][0], refs["lumped"][0]),
                           "split ref vs lumped ref": (refs["split"][0], refs["lumped"][0])}.items():
        d, scale = diff(a, ref, s)
        rows.append(f"{name}: {d:.3e} (rms {scale:.3e})")
    print(s, " | ".join(rows))
for v in ("split", "lumped"):
    s = runs[v][1]
    print(v, {k: s.get(k) for k in ("capture_time_s", "loss_time_s", "status", "position_error_rms_um", "volume_error_rel")})
    s = refs[v][1]
    print(v, "ref", {k: s.get(k) for k in ("capture_time_s", "loss_time_s", "status", "position_error_rms_um", "volume_error_rel")})

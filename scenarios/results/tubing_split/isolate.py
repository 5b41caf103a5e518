"""Why the closed-loop split and lumped 1e-6 references differ by more than 1e-6: (a) open loop
(no controller: bench_device_open_loop, valves on voltage profiles, pumps on profiles) the two
agree to the tolerance; (b) closed loop, the first instant a controller command differs.

Run from the repository root: python scenarios/results/tubing_split/isolate.py
"""
import re
import tempfile
from pathlib import Path
import numpy as np
from cosim.run import run_scenario
from cosim.scenario import read_scenario

TMP = Path(tempfile.mkdtemp(prefix="tubing_split_"))


def variant(path, lumped):
    text = Path(path).read_text()
    if lumped:
        text = text.replace("assembly: components.device:STRETCHER", "assembly: components.device:LUMPED_STRETCHER")
        text = re.sub(r",\s*tubing_main\.volume_stored[^\]]*\]", "]", text)
    out = TMP / f"{Path(path).stem}_{'lumped' if lumped else 'split'}.yaml"
    out.write_text(text.replace("tuning: scenarios/", f"tuning: {Path.cwd()}/scenarios/"))
    return out

def run(path, lumped, over):
    spec, raw = read_scenario(variant(path, lumped), over)
    return run_scenario(spec, raw, progress=False, plots=False).arrays

if __name__ == "__main__":
    over = ["duration=3 s", "master={type: hybrid, step: 50 ms, tolerance: 1e-6}",
            "outputs=[chip.p_inlet, chip.p_centre, chip.p_valve_left, chip.strain_rate, chip.x_stagnation, valve_left.gap]"]
    a, b = (run("scenarios/bench_device_open_loop.yaml", lz, over) for lz in (False, True))
    print("(a) open loop, 3 s, hybrid 1e-6, split vs lumped at the split run's instants:")
    for s in ("chip.p_inlet", "chip.p_centre", "chip.p_valve_left", "chip.strain_rate", "chip.x_stagnation", "valve_left.gap"):
        r = np.interp(a["time"], b["time"], b[s])
        print(f"  {s}: max |diff| {np.max(np.abs(a[s] - r)):.3e}, max |value| {np.max(np.abs(r)):.3e}")
    over = ["duration=6 s", "components.camera.parameters.fidelity=ideal",
            "master={type: hybrid, step: 50 ms, tolerance: 1e-6}"]
    a, b = (run("scenarios/hold_and_ramp.yaml", lz, over) for lz in (False, True))
    print("(b) closed loop, 6 s, hybrid 1e-6: instants recorded", len(a["time"]), len(b["time"]))
    n = min(len(a["time"]), len(b["time"]))
    same_t = np.array_equal(a["time"][:n], b["time"][:n])
    print("  same instants up to n:", same_t)
    for s in ("controller.command_left", "controller.command_right"):
        d = np.abs(np.asarray(a[s][:n]) - np.asarray(b[s][:n]))
        k = int(np.argmax(d > 0)) if np.any(d > 0) else None
        print(f"  {s}: first differing at t = {a['time'][k] if k is not None else None}, diff there {d[k] if k is not None else 0:.3e} V, max {d.max():.3e} V")
        if k is not None:
            print("    before it, max |diff| of chip.p_inlet:", float(np.max(np.abs(np.asarray(a['chip.p_inlet'][:k]) - np.asarray(b['chip.p_inlet'][:k])))),
                  "and transport.x:", float(np.max(np.abs(np.asarray(a['transport.x'][:k]) - np.asarray(b['transport.x'][:k])))))

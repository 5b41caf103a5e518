"""The main job (13 s, rendered camera) with the code of ROOT (first on sys.path), recording per
camera frame the analysis window's half-width (camera.window_half_width's result, 0 for a
full-ROI frame) and the measured x: for comparing runs whose camera measurements differ by
round-off (README, closed loop).

    python window_sizes.py ROOT OUT.json
"""
import json
import sys

root, out = sys.argv[1], sys.argv[2]
sys.path.insert(0, root)
import components.camera.camera as camera  # noqa: E402
from components.studies.benchmarks import SCEN  # noqa: E402
from cosim.run import run_scenario  # noqa: E402
from cosim.scenario import read_scenario  # noqa: E402

assert camera.__file__.startswith(root), camera.__file__
rows = []
half_width = camera.window_half_width
render = camera.Camera._render


def logged_half_width(*a):
    rows[-1][0] = half_width(*a)
    return rows[-1][0]


def logged_render(self, cell, t_mid):
    rows.append([0, None])
    meas = render(self, cell, t_mid)
    rows[-1][1] = None if meas is None else meas["x_meas"]
    return meas


camera.window_half_width = logged_half_width
camera.Camera._render = logged_render
spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", ["duration=13 s"])
res = run_scenario(spec, raw, progress=False, plots=False)
json.dump({"root": root, "frames": rows, "position_error_rms_um": res.summary["position_error_rms_um"]},
          open(out, "w"))
print(root, len(rows), res.summary["position_error_rms_um"])

"""The camera's per-frame centre error in the device, against the true path (issue 16, s11-e).

Runs the main job (scenarios/hold_and_ramp.yaml: 60 fps, rendered camera, the held cell) with the
camera's outputs and the cell's velocity recorded too (and, optionally, key=value overrides such as
components.camera.parameters.centre_method=fit), then for every delivered frame compares the
measured centre with the camera's truth, the centre at the exposure midpoint
x(t_k) + vx(t_k) t_exp / 2 (camera.py's own formula; t_k = t_meas - t_exp / 2 is a communication
instant, the camera's sampling event).  Frames from the capture time + 0.5 s on (the held cell).
Prints and writes OUT_DIR/device_noise.json: per axis the mean and standard deviation of the error,
the lag-1 autocorrelation, and per level (controller.level).
Usage (repository root): python scenarios/results/measurement/s11e_device_noise.py OUT_DIR [key=value ...]
"""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

from cosim.results import load_results

out = Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)
doc = yaml.safe_load(Path("scenarios/hold_and_ramp.yaml").read_text())
doc["outputs"] = list(doc["outputs"]) + ["camera.x_meas", "camera.y_meas", "camera.t_meas", "transport.vx",
                                         "transport.vy"]
scenario = out / "scenario.yaml"
scenario.write_text(yaml.safe_dump(doc, sort_keys=False))
cmd = ["cosim", "run", str(scenario), "--out", str(out / "run"), "--no-plots", "--quiet"]
for kv in sys.argv[2:]:
    cmd += ["--set", kv]
if not (out / "run" / "results.h5").exists():       # an existing run is analysed again, not re-run
    subprocess.run(cmd, check=True)
res = load_results(out / "run" / "results.h5")
t = res.frame.index.values


def sig(name):
    return res.frame[name].values.astype(float)


summary = json.loads((out / "run" / "summary.json").read_text())
t_exp = 2.0e-3                                   # bench_60fps exposure (cameras.yaml)
tm, found = sig("camera.t_meas"), sig("camera.found")
new = np.flatnonzero((np.diff(tm, prepend=-1.0) != 0) & (found > 0))
t_cap = float(summary["outputs"]["capture_time_s"]) if "outputs" in summary else float(summary["capture_time_s"])
rows = []
for i in new:
    tk = tm[i] - t_exp / 2
    j = int(np.argmin(np.abs(t - tk)))
    if abs(t[j] - tk) > 1e-9 or tm[i] < t_cap + 0.5:
        continue
    xt = sig("transport.x")[j] + sig("transport.vx")[j] * t_exp / 2
    yt = sig("transport.y")[j] + sig("transport.vy")[j] * t_exp / 2
    rows.append((tm[i], sig("camera.x_meas")[i] - xt, sig("camera.y_meas")[i] - yt, sig("controller.level")[i]))
r = np.array(rows)


def stats(e):
    return {"n": int(e.size), "mean_nm": 1e9 * float(e.mean()), "std_nm": 1e9 * float(e.std(ddof=1)),
            "lag1_autocorr": float(np.corrcoef(e[:-1], e[1:])[0, 1])}


result = {"overrides": sys.argv[2:], "capture_time_s": t_cap, "x": stats(r[:, 1]), "y": stats(r[:, 2]),
          "per_level": {str(int(lv)): {"x": stats(r[r[:, 3] == lv, 1]), "y": stats(r[r[:, 3] == lv, 2])}
                        for lv in np.unique(r[:, 3]) if np.sum(r[:, 3] == lv) > 10},
          "summary": summary}
(out / "device_noise.json").write_text(json.dumps(result, indent=1, default=str))
print(json.dumps({k: v for k, v in result.items() if k != "summary"}, indent=1))

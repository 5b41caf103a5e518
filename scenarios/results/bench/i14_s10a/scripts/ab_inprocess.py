"""Interleaved A/B in one process: the main job (hold_and_ramp, duration, camera) run alternately
with the code at A and at B (snapshot.sh folders), ROUNDS times.  Before each run the `cosim` and
`components` packages are purged from sys.modules and the variant's folder is put first on
sys.path, so both variants run in the same process under the same load.  Each run: simulation
wall and CPU, master steps, the sha256 of every recorded array and the summary (the framework
must not change a number).  python ab_inprocess.py DURATION CAMERA ROUNDS A B"""
import hashlib
import json
import os
import sys

import numpy as np

dur, camera, rounds, paths = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:6]


def use(path):
    for name in [m for m in sys.modules if m.split(".")[0] in ("cosim", "components")]:
        del sys.modules[name]
    sys.path[:] = [path] + [p for p in sys.path if p not in paths]


def run_once(path):
    use(path)
    from cosim.run import run_scenario
    from cosim.scenario import read_scenario
    from components.studies.benchmarks import SCEN
    import cosim
    assert cosim.__file__.startswith(path), cosim.__file__
    spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"duration={dur}", f"components.camera.parameters.fidelity={camera}"])
    out = run_scenario(spec, raw, progress=False, plots=False)
    h = hashlib.sha256()
    for k in sorted(out.arrays):
        a = out.arrays[k]
        h.update(k.encode())
        h.update(np.ascontiguousarray(a.astype(float) if a.dtype != object else np.array([str(v) for v in a])).tobytes())
    summary = json.dumps({k: v for k, v in out.summary.items() if k != "wall_time_s"}, sort_keys=True, default=str)
    return {"code": path, "load": os.getloadavg()[0], "sha256": h.hexdigest(), "summary_sha256": hashlib.sha256(summary.encode()).hexdigest(),
            "steps": out.stats["steps"], "solver_steps": out.stats.get("solver_steps"),
            "wall_s": out.summary["wall_time_s"], "cpu_s": out.stats["cpu_time_s"]}


rows = []
for r in range(rounds):
    for path in paths:
        row = dict(round=r, **run_once(path))
        rows.append(row)
        print(json.dumps(row), flush=True)
a = [x for x in rows if x["code"] == paths[0]]
b = [x for x in rows if x["code"] == paths[1]]
steps = a[0]["steps"]
print(json.dumps({"identical": len({(x["sha256"], x["summary_sha256"]) for x in rows}) == 1, "steps": steps,
                  "cpu_saved_per_event_us": [round(1e6 * (x["cpu_s"] - y["cpu_s"]) / steps, 1) for x, y in zip(a, b)],
                  "cpu_B_over_A": [round(y["cpu_s"] / x["cpu_s"], 4) for x, y in zip(a, b)],
                  "median_cpu_A_s": float(np.median([x["cpu_s"] for x in a])),
                  "median_cpu_B_s": float(np.median([x["cpu_s"] for x in b]))}))

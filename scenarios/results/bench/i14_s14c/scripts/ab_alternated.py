"""The main job (hold_and_ramp, its 16 s) with the code at A and at B (snapshot.sh folders), each
run in its own process, the order alternated per round (A B, B A, A B, ...: the second run of a
pair is slower whichever code it is, s12-f).  Each run: the simulation's wall and CPU
(summary wall_time_s, stats cpu_time_s; run_cpu_s: the process CPU of run_scenario, set-up included), master steps, the sha256 of every recorded array and of
the summary without wall_time_s, and the summary keys the brief compares.

    python ab_alternated.py CAMERA SEED ROUNDS A B >> OUT.jsonl     # one JSON line per run
    python ab_alternated.py --one ROOT CAMERA SEED                   # (one run; used by the above)
"""
import hashlib
import json
import os
import subprocess
import time
import sys

if sys.argv[1] == "--one":
    root, camera, seed = sys.argv[2], sys.argv[3], sys.argv[4]
    sys.path.insert(0, root)
    import numpy as np
    import cosim
    from cosim.run import run_scenario
    from cosim.scenario import read_scenario
    from components.studies.benchmarks import SCEN
    assert cosim.__file__.startswith(root), cosim.__file__
    spec, raw = read_scenario(SCEN / "hold_and_ramp.yaml", [f"components.camera.parameters.fidelity={camera}",
                                                           f"components.camera.parameters.seed={seed}"])
    c0 = time.process_time()
    out = run_scenario(spec, raw, progress=False, plots=False)
    run_cpu = time.process_time() - c0
    h = hashlib.sha256()
    for k in sorted(out.arrays):
        a = out.arrays[k]
        h.update(k.encode())
        h.update(np.ascontiguousarray(a.astype(float) if a.dtype != object else np.array([str(v) for v in a])).tobytes())
    s = out.summary
    summary = json.dumps({k: v for k, v in s.items() if k != "wall_time_s"}, sort_keys=True, default=str)
    print(json.dumps({"code": root, "camera": camera, "seed": int(seed), "load": os.getloadavg()[0],
                      "sha256": h.hexdigest(), "summary_sha256": hashlib.sha256(summary.encode()).hexdigest(),
                      "steps": out.stats["steps"], "wall_s": s["wall_time_s"], "cpu_s": out.stats["cpu_time_s"],
                      "run_cpu_s": run_cpu,
                      **{k: s.get(k) for k in ("capture_time_s", "levels_completed", "highest_strain_rate_held_per_s",
                                               "position_error_rms_um", "strain_rate_estimate_error_rel",
                                               "status_reason")}}), flush=True)
    sys.exit(0)
camera, seed, rounds, roots = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:6]
for r in range(rounds):
    for root in (roots if r % 2 == 0 else roots[::-1]):
        line = subprocess.run([sys.executable, __file__, "--one", root, camera, seed], cwd=root,
                              capture_output=True, text=True, check=True).stdout.strip().splitlines()[-1]
        print(json.dumps({"round": r, **json.loads(line)}), flush=True)

"""Per camera and seed: each code's simulation CPU per run, set-up CPU (the run's process CPU
minus the simulation's), the new/base ratio per round and their geometric mean (even rounds ran
base first, odd rounds final first: the mean cancels the order bias), the load, and the summary
keys of each code (identical within a code over rounds, or listed).

    python table_ab.py AB_MAINJOB.jsonl BASE_ROOT FINAL_ROOT
"""
import json
import math
import sys

runs = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
base, final = sys.argv[2], sys.argv[3]
KEYS = ("capture_time_s", "levels_completed", "highest_strain_rate_held_per_s", "position_error_rms_um",
        "strain_rate_estimate_error_rel", "status_reason")
for cam, seed in sorted({(r["camera"], r["seed"]) for r in runs}):
    sel = [r for r in runs if (r["camera"], r["seed"]) == (cam, seed)]
    by = {c: [r for r in sel if r["code"] == c] for c in (base, final)}
    ratios = [f["cpu_s"] / b["cpu_s"] for b, f in zip(by[base], by[final])]
    geo = math.exp(sum(map(math.log, ratios)) / len(ratios))
    print(f"{cam} seed {seed}: load {min(r['load'] for r in sel):.1f}-{max(r['load'] for r in sel):.1f}")
    for c, name in ((base, "base"), (final, "final")):
        rs = by[c]
        cpu = ", ".join("%.3f" % r["cpu_s"] for r in rs)
        wall = ", ".join("%.3f" % r["wall_s"] for r in rs)
        setup = ", ".join("%.3f" % (r["run_cpu_s"] - r["cpu_s"]) for r in rs)
        print(f"  {name}: sim CPU {cpu}; wall {wall}; set-up CPU {setup}; steps {rs[0]['steps']}")
        summ = {k: sorted({json.dumps(r[k]) for r in rs}) for k in KEYS}
        print("    " + "; ".join(f"{k}={' | '.join(v)}" for k, v in summ.items()))
        print(f"    sha256 arrays {sorted({r['sha256'][:12] for r in rs})}")
    print(f"  final/base CPU per round {', '.join(f'{x:.3f}' for x in ratios)}; geometric mean {geo:.3f}")

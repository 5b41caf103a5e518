"""The main job's summary keys over camera seeds, base against final (one run each per seed,
ab_alternated.py's JSON lines, any files): per camera and code the values per seed, their mean
and standard deviation.

    python seed_spread.py RUNS.jsonl [RUNS.jsonl ...]
"""
import json
import statistics as st
import sys

runs = [json.loads(line) for f in sys.argv[1:] for line in open(f) if line.strip()]
KEYS = ("position_error_rms_um", "highest_strain_rate_held_per_s", "strain_rate_estimate_error_rel", "capture_time_s",
        "levels_completed")
for cam in sorted({r["camera"] for r in runs}):
    for code in sorted({r["code"] for r in runs}):
        one = {}
        for r in runs:
            if r["camera"] == cam and r["code"] == code:
                one.setdefault(r["seed"], r)          # the first run of a seed (the code is deterministic)
        seeds = sorted(one)
        print(f"{cam} {code}: seeds {seeds}; status {sorted({one[s]['status_reason'] for s in seeds})}")
        for k in KEYS:
            v = [one[s][k] for s in seeds]
            print(f"  {k}: {', '.join('%.5g' % x for x in v)}; mean {st.mean(v):.5g} sd {st.pstdev(v):.3g}")

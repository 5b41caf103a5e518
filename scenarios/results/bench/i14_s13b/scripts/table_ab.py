"""Table of ab_alternated.py's runs: per camera and seed, each variant's simulation CPU and wall
(median over its runs), the B/A CPU ratio per round (A and B of one round ran back to back, the
order alternated), whether every recorded array and the summary hashed the same, and the
summary keys the brief compares.

    python table_ab.py RUNS.jsonl A_ROOT B_ROOT   # -> markdown on stdout
"""
import json
import statistics as st
import sys

rows = [json.loads(line) for line in open(sys.argv[1])]
a, b = sys.argv[2], sys.argv[3]
print("| camera | seed | A cpu [s] | B cpu [s] | B/A cpu per round | A wall | B wall | arrays+summary identical | load | capture [s] | levels | highest held [1/s] | RMS A / B [um] |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for cam in dict.fromkeys(r["camera"] for r in rows):
    for seed in dict.fromkeys(r["seed"] for r in rows if r["camera"] == cam):
        rs = [r for r in rows if r["camera"] == cam and r["seed"] == seed]
        ra = [r for r in rs if r["code"] == a]
        rb = [r for r in rs if r["code"] == b]
        ratios = []
        for rnd in sorted({r["round"] for r in rs}):
            x = [r for r in ra if r["round"] == rnd]
            y = [r for r in rb if r["round"] == rnd]
            if x and y:
                ratios.append(round(y[0]["cpu_s"] / x[0]["cpu_s"], 3))
        same = len({(r["sha256"], r["summary_sha256"]) for r in rs}) == 1
        print(f"| {cam} | {seed} | {st.median(r['cpu_s'] for r in ra):.3f} | {st.median(r['cpu_s'] for r in rb):.3f} | "
              f"{', '.join(map(str, ratios))} | {st.median(r['wall_s'] for r in ra):.3f} | {st.median(r['wall_s'] for r in rb):.3f} | "
              f"{same} | {min(r['load'] for r in rs):.1f}-{max(r['load'] for r in rs):.1f} | "
              f"{ra[0]['capture_time_s']:.4f} / {rb[0]['capture_time_s']:.4f} | {ra[0]['levels_completed']} / {rb[0]['levels_completed']} | "
              f"{ra[0]['highest_strain_rate_held_per_s']:.3f} / {rb[0]['highest_strain_rate_held_per_s']:.3f} | "
              f"{ra[0]['position_error_rms_um']:.4f} / {rb[0]['position_error_rms_um']:.4f} |")

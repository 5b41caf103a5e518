"""Medians (and ranges) of ab_time_parts.py output per code: simulation CPU and wall, framework per event.
python summarise_ab.py FILE.jsonl [...]"""
import json
import statistics
import sys

for path in sys.argv[1:]:
    runs = [json.loads(line) for line in open(path)]
    for code in dict.fromkeys(r["code"] for r in runs):
        rs = [r for r in runs if r["code"] == code]
        fw = [r["per_event_us"]["framework"] for r in rs]
        cpu = [r["sim_cpu_s"] for r in rs]
        print(json.dumps({"file": path.split("/")[-1], "code": code, "runs": len(rs),
                          "load": [round(min(r["load_before"] for r in rs), 2), round(max(r["load_before"] for r in rs), 2)],
                          "sim_cpu_s": round(statistics.median(cpu), 4), "sim_wall_s": round(statistics.median(r["sim_wall_s"] for r in rs), 4),
                          "framework_us": round(statistics.median(fw), 1), "framework_range": [min(fw), max(fw)],
                          "solver_us": round(statistics.median(r["per_event_us"]["solver"] for r in rs), 1),
                          "master_steps": rs[0]["master_steps"]}))

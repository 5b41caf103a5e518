"""PNG of this session's numbers: real-time factors per master and camera (bench_rt/bench.json)
and the per-frame profile of Radau against Rodas (profile_radau_rodas.jsonl, shares applied to
the bench's CPU time).  python plot_s8.py (from scenarios/results/bench/i14_s8)."""
import json

import matplotlib.pyplot as plt
import numpy as np

rt = json.load(open("bench_rt/bench.json"))["realtime"]
prof = [json.loads(line) for line in open("profile_radau_rodas.jsonl")]
fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
names = ["gauss_seidel_1ms", "hybrid_radau", "hybrid_cvodes", "hybrid"]
labels = ["Gauss-Seidel 1 ms", "hybrid Radau (s7)", "hybrid CVODES 1e-4", "hybrid Rodas (default)"]
x = np.arange(len(names))
for k, (cam, off) in enumerate((("ideal", -0.2), ("render", 0.2))):
    a.bar(x + off, [rt[cam][n]["realtime_cpu"] for n in names], 0.4, label=f"{cam} camera")
a.set_xticks(x, labels, rotation=15, fontsize=8)
a.set_ylabel("device s per CPU s (real-time factor)")
a.set_title("hold_and_ramp 12 s, one process")
a.legend()
cpu = {"hybrid_radau": rt["ideal"]["hybrid_radau"]["cpu_s"], "hybrid": rt["ideal"]["hybrid"]["cpu_s"]}
parts = ["solver", "controller", "framework", "indicators", "camera"]
bottom = np.zeros(2)
for part in parts:
    v = np.array([p["parts_s"][part] / p["total_s"] * c / p["frames"] * 1e3
                  for p, c in zip(prof, (cpu["hybrid_radau"], cpu["hybrid"]))])
    b.bar([0, 1], v, 0.5, bottom=bottom, label=part)
    bottom += v
b.set_xticks([0, 1], ["Radau (session 7)", "Rodas (session 8)"])
b.set_ylabel("ms per 60 fps frame (ideal camera)")
b.axhline(1e3 / 60 / 100, color="k", ls="--", lw=0.8)
b.text(1.3, 1e3 / 60 / 100, "100x budget", fontsize=7, va="bottom", ha="right")
b.legend(fontsize=8)
b.set_title("per-frame cost by part")
fig.tight_layout()
fig.savefig("realtime_profile.png", dpi=120)
print("realtime_profile.png")

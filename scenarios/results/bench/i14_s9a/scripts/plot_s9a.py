"""PNG of this session's measurements: simulation CPU of the interleaved A/B and the cProfile
parts per 60 fps frame, Python RODAS4 step against the compiled one.
python plot_s9a.py AB.jsonl PROFILE.jsonl OUT.png"""
import json
import sys

import matplotlib.pyplot as plt
import numpy as np

ab = [json.loads(line) for line in open(sys.argv[1])]
prof = [json.loads(line) for line in open(sys.argv[2])]
fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
for name, colour in (("python", "tab:blue"), ("compiled", "tab:orange")):
    rows = [r for r in ab if r["run"] == name]
    a1.plot([r["round"] for r in rows], [r["sim_cpu_s"] for r in rows], "o-", color=colour,
            label=f"{name} step (cell error {np.mean([r['position_rms_um'] for r in rows]):.4f} um)")
a1.set_xlabel("round (interleaved)")
a1.set_ylabel("simulation CPU [s] for 13 s")
a1.set_ylim(bottom=0)
a1.set_title("hold_and_ramp, ideal camera, hybrid Rodas 1e-3")
a1.legend(fontsize=8)
parts = list(prof[0]["per_frame_ms"])
x = np.arange(len(parts))
for k, row in enumerate(prof):
    compiled = "compiled_step: true" in row["master"]
    a2.bar(x + 0.4 * k - 0.2, [row["per_frame_ms"][p] for p in parts], 0.4,
           label="compiled step" if compiled else "Python step", color="tab:orange" if compiled else "tab:blue")
a2.set_xticks(x, parts, rotation=20)
a2.set_ylabel("ms per 60 fps frame (under cProfile)")
a2.set_title("profile_parts.py, 13 s")
a2.legend()
fig.tight_layout()
fig.savefig(sys.argv[3], dpi=110)

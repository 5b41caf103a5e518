"""s12-e plot: left, the 1.3 edge of s12-d's committed 60 fps rows on the linear loop without and
with the valves' 1 kHz DAC latch (s12e_latch_loop_s12d_rows.json); right, the device's 1.3-case
runs at 47-51 1/s per variant (s12e_runs.jsonl): time of the loss, or held to the end of the hold.
Usage (repository root): python scenarios/results/envelope/s12e_plot.py  -> s12e_study.png"""
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

E = Path("scenarios/results/envelope")
lin = json.loads((E / "s12e_latch_loop_s12d_rows.json").read_text())["rows"]
fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
es = [r["e"] for r in lin]
for key, lab in (("no_latch", "no latch (the design model)"), ("latch_1kHz", "1 kHz DAC latch (periodic loop)"),
                 ("lti_mean_latch", "LTI at L + mean latch")):
    a.plot(es, [r[key][1] for r in lin], "o-", label=lab)
a.axhline(1.3, color="k", lw=0.8, ls="--")
a.set_xlabel("e [1/s]")
a.set_ylabel("upper gain edge k_hi")
a.set_title("s12-d rows, linear loop, 60 fps, L = 15.667 ms")
a.legend(fontsize=8)
runs = [json.loads(line) for line in (E / "s12e_runs.jsonl").read_text().splitlines() if line.strip()]
groups = {}
for r in runs:
    o = r["result"].get("outputs", {})
    if r["factor"] != 1.3 or not o:
        continue
    v = r["name"].split("_")[0]
    t = o.get("device_time_s") if o.get("status") == "lost" else 8.53
    groups.setdefault(v, []).append((r["e"], t, o.get("status") == "lost"))
labels = {"base": "s12-d rows", "dac6k": "s12-d rows, 6 kHz DAC", "mean": "s12-d rows, mean pumps",
          "meandac6k": "mean pumps + 6 kHz", "latch": "rows robust to the latch", "latchtruee": "latch rows, true e",
          "eratio": "rows robust to e x 1.03", "ideal": "s12-d rows, ideal camera",
          "latchideal": "latch rows, ideal camera", "idealdac": "s12-d rows, ideal DAC", "latchidealdac": "latch rows, ideal DAC",
          "latchdmax03": "latch rows, delta_max 0.3 V", "latchsteps5": "latch rows, 5 climb steps"}
for i, (v, pts) in enumerate(sorted(groups.items())):
    for e, t, lost in pts:
        b.plot(e + 0.04 * (i - 6), t, "x" if lost else "o", color=plt.cm.tab20(i), ms=8)
    b.plot([], [], "o", color=plt.cm.tab20(i), label=labels.get(v, v))
b.axhline(8.53, color="k", lw=0.8, ls="--")
b.set_xlabel("hold e [1/s]")
b.set_ylabel("loss time [s] (x), held to 8.53 s (o)")
b.set_title("device, 1.3 case (hold from ~5.7 s)")
b.legend(fontsize=6, ncol=2)
fig.tight_layout()
fig.savefig(E / "s12e_study.png", dpi=110)
print("wrote", E / "s12e_study.png")

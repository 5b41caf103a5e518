"""Plot of frame_costs.py's JSON: CPU per camera frame along the main job (median over the
repeats), before / after, and the mean per frame path.

    python plot_frames.py FRAME_COSTS.json OUT.png
"""
import json
import sys

import matplotlib.pyplot as plt
import numpy as np

res = json.load(open(sys.argv[1]))
kind = np.array(res["kind"])
fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.2), gridspec_kw={"width_ratios": [3, 1]})
k = np.arange(res["frames"])
for v, colour in (("before", "tab:red"), ("after", "tab:blue")):
    c = np.median(np.array(res["cpu_ms"][v]), axis=0)
    ax.plot(k, c, ".", ms=2.5, color=colour, label=f"{v}: mean {c.mean():.2f} ms")
ax.set_yscale("log")
ax.set_xlabel("camera frame of the main job (60 fps, 13 s)")
ax.set_ylabel("CPU per frame (ms, median of %d repeats)" % res["repeats"])
ax.legend(loc="upper right")
ax.set_title("rendered camera, recorded inputs replayed interleaved (load at end %.1f)" % res["load_end"][0])
x = np.arange(3)
for i, (v, colour) in enumerate((("before", "tab:red"), ("after", "tab:blue"))):
    vals = [np.median(res[f"{v}_window_ms_per_frame_per_repeat"]), np.median(res[f"{v}_full_ms_per_frame_per_repeat"]),
            np.median(res[f"{v}_ms_per_frame_per_repeat"])]
    bx.bar(x + 0.38 * i, vals, 0.38, color=colour, label=v)
bx.set_xticks(x + 0.19, ["window\n(%d)" % (kind == "window").sum(), "full ROI\n(%d)" % (kind == "full").sum(), "all"])
bx.set_ylabel("mean CPU per frame (ms)")
bx.legend()
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)

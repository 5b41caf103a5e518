"""seeds.png: the closed-loop main job (rendered camera) per camera seed: before (main at
dba1f8f), after (this branch) and before with sigma_meas x (1 + 3e-14) (a round-off-sized
change), for the keys that move; read from data/seeds/*/summary.json.

    python plot_seeds.py
"""
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

here = Path(__file__).resolve().parent.parent
seeds = (2, 3, 5)
variants = (("before", "tab:grey", "o"), ("after", "tab:blue", "s"), ("before_sigma_bump", "tab:orange", "^"))
keys = (("highest_strain_rate_held_per_s", "highest e held [1/s]"), ("position_error_rms_um", "position RMS [um]"),
        ("strain_rate_estimate_error_rel", "e estimate error (rel)"), (3, "level 4 mean D"), (4, "level 5 mean D"))
fig, axes = plt.subplots(1, len(keys), figsize=(14, 3.4))
for ax, (key, label) in zip(axes, keys):
    for j, (v, colour, marker) in enumerate(variants):
        for i, seed in enumerate(seeds):
            s = json.loads((here / "data" / "seeds" / f"render_seed{seed}_{v}" / "summary.json").read_text())
            y = s[key] if isinstance(key, str) else s["D_at_hold_levels"][key]["D"]
            err = None if isinstance(key, str) else s["D_at_hold_levels"][key]["D_sigma_mean"]
            ax.errorbar(i + (j - 1) * 0.2, y, yerr=err, fmt=marker, color=colour, ms=5, capsize=2,
                        label=v if i == 0 else None)
    ax.set_xticks(range(len(seeds)), [f"seed {s}" for s in seeds])
    ax.set_title(label, fontsize=9)
    ax.tick_params(labelsize=8)
axes[0].legend(fontsize=7)
fig.suptitle("main job, rendered camera, per seed (error bars: the level mean's standard error)", fontsize=10)
fig.tight_layout()
fig.savefig(here / "seeds.png", dpi=110)

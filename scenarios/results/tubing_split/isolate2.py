"""Closed loop, the main job's quantising DACs and ideal DACs (no quantisation of the valve
command): split vs lumped at hybrid 1e-6, 6 s.

Run from the repository root: python scenarios/results/tubing_split/isolate2.py
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from isolate import run  # noqa: E402
import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
DAC = [f"components.{v}.parameters.ideal_dac=true" for v in ("valve_left", "valve_right")]
for label, extra in (("quantising DAC (as the main job)", []), ("ideal DAC", DAC)):
    over = ["duration=6 s", "components.camera.parameters.fidelity=ideal",
            "master={type: hybrid, step: 50 ms, tolerance: 1e-6}"] + extra
    a, b = (run("scenarios/hold_and_ramp.yaml", lz, over) for lz in (False, True))
    print(label)
    for s in ("chip.p_inlet", "chip.p_valve_left", "chip.x_stagnation", "transport.x", "controller.command_left"):
        r = np.interp(a["time"], b["time"], np.asarray(b[s], float))
        d = np.abs(np.asarray(a[s], float) - r)
        print(f"  {s}: max |split - lumped| {d.max():.3e} (t = {a['time'][int(np.argmax(d))]:.3f} s), max |value| {np.max(np.abs(r)):.3e}")
        for ax, name, scale, unit in ((axes[0], "chip.p_inlet", 1.0, "Pa"), (axes[1], "transport.x", 1e6, "um")):
            if s == name:
                ax.semilogy(a["time"], np.maximum(d * scale, 1e-16), label=label)
                ax.set_ylabel(f"|split - lumped| {name} ({unit})")
axes[0].set_title("hold_and_ramp 6 s, hybrid 1e-6: tubing as components vs lumped in the chip")
axes[1].set_xlabel("t (s)")
for ax in axes:
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
fig.tight_layout()
fig.savefig(Path(__file__).parent / "split_vs_lumped.png", dpi=110)

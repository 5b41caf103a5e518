"""PNG plots of recorded signals, one figure per component (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .results import RunResults  # noqa: E402


# Fixed margins in inches (tight_layout draws every figure twice: half of the plotting time).
WIDTH_IN, PANEL_IN, LEFT_IN, RIGHT_IN, TOP_IN, BOTTOM_IN = 7.0, 1.6, 1.0, 0.2, 0.6, 0.5


def plot_components(results: RunResults, out_dir: str | Path, max_panels: int = 12) -> list[Path]:
    """One PNG per component with a panel per recorded output against time."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    t = results.frame.index.values
    for comp in results.components:
        frame = results.component(comp)
        cols = list(frame.columns)[:max_panels]
        height = PANEL_IN * len(cols) + TOP_IN + BOTTOM_IN
        fig, axes = plt.subplots(len(cols), 1, figsize=(WIDTH_IN, height), sharex=True, squeeze=False,
                                 gridspec_kw=dict(left=LEFT_IN / WIDTH_IN, right=1 - RIGHT_IN / WIDTH_IN,
                                                  top=1 - TOP_IN / height, bottom=BOTTOM_IN / height, hspace=0.25))
        for ax, col in zip(axes[:, 0], cols):
            ax.plot(t, frame[col].values, lw=1)
            unit = results.units.get(f"{comp}.{col}", "")
            ax.set_ylabel(f"{col}\n[{unit or '-'}]", fontsize=8)
            ax.grid(alpha=0.3)
        axes[-1, 0].set_xlabel("time [s]")
        fig.suptitle(comp)
        path = out_dir / f"{comp}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths

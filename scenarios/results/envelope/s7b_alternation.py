"""Usage: python scenarios/results/envelope/s7b_alternation.py RUN_DIR [FRAME_S]

Issue 16 part B: per 0.1 s window of a one_run.py record (RUN_DIR/results.h5), sampled once a
frame (default 1 ms): the chip's mean e, the command's std, the lag-1 autocorrelation of the
command high-passed (minus its 9-frame running mean; near -1 = a frame-to-frame alternation,
the Nyquist frequency) and the std of the chip's xs."""
import sys

import h5py
import numpy as np

T = float(sys.argv[2]) if len(sys.argv) > 2 else 1e-3
with h5py.File(f"{sys.argv[1]}/results.h5") as f:
    t = f["time"][:]
    d, e, xs = (f[f"signals/{n}"][:] for n in ("controller/delta", "chip/strain_rate", "chip/x_stagnation"))
tk = np.arange(1.3, t[-1], T)
i = np.searchsorted(t, tk + 0.2 * T) - 1          # the value held after each frame's command
D, E, XS = d[i], e[i], xs[i]
W = int(round(0.1 / T))
print("  t [s]  e [1/s]  delta std [mV]  lag-1 corr (high-pass)  xs std [um]")
for a in range(0, len(D) - W, W):
    s = slice(a, a + W)
    hp = (D[s] - np.convolve(D[s], np.ones(9) / 9, "same"))[5:-5]
    print(f"  {tk[a]:5.2f}  {E[s].mean():7.1f}  {D[s].std() * 1e3:10.2f}  {np.corrcoef(hp[:-1], hp[1:])[0, 1]:+14.2f}"
          f"  {XS[s].std() * 1e6:14.3f}")

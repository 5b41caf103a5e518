"""s12-e: the 60 fps loop's parts identified from a run's recorded arrays (issue 16), in the hold
(the top level, e estimate within 2 % of its final value), on the frame grid t_k = k T:

* transport (cell past the stagnation point): x_{k+1} = xs_eff + (x_k - xs_eff) exp(c e_k T),
  xs_eff = w xs_k + (1 - w) xs_{k+1} (the command of frame k moves xs right after t_k, or at the
  DAC's next update), e_k the chip's true e; least squares in (c, w).  c = 1: the cell follows
  the chip's e about the chip's stagnation point exactly.
* valve + chip: xs_{k+1} = sum_j g_j delta_{k-j} + const (FIR, 40 frames); the sums of g to
  lag 1 / 5 / 10 against the controller's nominal G: the run's commissioned schedule
  (``plant_gain_schedule`` of the resolved scenario in results.h5, not the tuned file's) at the
  true e and the valves' mean gap; the loop's true/model gain is then f x (identified / G).
* the gain the cell sees per frame: xs_eff_k = (x_{k+1} - x_k a) / (1 - a), a = exp(e_k T) (the
  constant stagnation point over frame k that moves x_k to x_{k+1}), regressed on G_k delta_k and
  G_k delta_{k-1}, G_k the run's schedule at the controller's e estimate and the valves' mean
  gap (what the controller uses); weights summing to 1: the loop gain is the model's, the
  delta_{k-1} weight is the part of the frame before the DAC latches the new command.
  ``--window T0,T1`` takes the frames in [T0, T1] instead of the hold (e.g. the climb).
* measurement: the tracker's x estimate at t_k against x_k and x_{k-1} (the frame shows the
  cell at t_{k-1} + t_exp / 2: expected ~1 + e t_exp / 2 on x_{k-1}).

Usage (repository root): python scenarios/results/envelope/s12e_identify.py RUN_DIR ... [--window T0,T1] [--json OUT]
"""
import json
import sys

import h5py
import numpy as np
import yaml
from scipy.optimize import least_squares

from components.control.design_plant import gain_schedule

T = 1.0 / 60.0


def identify(run, window=None):
    f = h5py.File(f"{run}/results.h5", "r")
    s, t = f["signals"], f["time"][:]
    keys = ("transport/x", "chip/x_stagnation", "chip/strain_rate", "controller/delta", "controller/strain_rate_est",
            "controller/level", "controller/phase", "controller/x_est", "valve_left/gap", "valve_right/gap")
    fr = np.isclose(np.round(t / T) * T, t, atol=1e-7)
    x, xs, e, d, ee, lev, ph, xe, g1, g2 = [s[k][:][fr] for k in keys]
    i0 = np.nonzero((lev == lev.max()) & (ph == 4))[0]
    ef = np.median(ee[i0][-60:])
    h = i0[np.abs(ee[i0] - ef) < 0.02 * ef]
    if window:
        tt = t[fr]
        h = np.nonzero((tt >= window[0]) & (tt <= window[1]))[0]
    k = h[(h > 41) & (h + 1 < len(x))]
    # transport
    res = lambda p: (x[k + 1] - (p[1] * xs[k] + (1 - p[1]) * xs[k + 1])
                     - (x[k] - (p[1] * xs[k] + (1 - p[1]) * xs[k + 1])) * np.exp(p[0] * e[k] * T)) * 1e6
    c, w = least_squares(res, [1.0, 0.0]).x
    # valve + chip
    A = np.c_[np.array([d[k - j] for j in range(40)]).T, np.ones(len(k))]
    gf = np.linalg.lstsq(A, xs[k + 1], rcond=None)[0][:40]
    cum = np.cumsum(gf)
    par = yaml.safe_load(f.attrs["scenario"])["components"]["controller"]["parameters"]
    G = gain_schedule(par["plant_gain_schedule"], -1.0)(float(e[h].mean()), float(np.mean(0.5 * (g1[h] + g2[h]))))
    # the gain per frame
    a = np.exp(e[k] * T)
    xs_eff = (x[k + 1] - x[k] * a) / (1 - a)
    gap = 0.5 * (g1 + g2)
    sched = gain_schedule(par["plant_gain_schedule"], -1.0)
    Gk = np.array([sched(float(v), float(hh)) for v, hh in zip(ee[k], gap[k])])
    fg = np.linalg.lstsq(np.c_[Gk * d[k], Gk * d[k - 1], np.ones(len(k))], xs_eff, rcond=None)[0][:2]
    # measurement
    m = np.linalg.lstsq(np.c_[x[k], x[k - 1], np.ones(len(k))], xe[k], rcond=None)[0]
    return dict(run=run, hold_s=[round(float(t[fr][h[0]]), 3), round(float(t[fr][h[-1]]), 3)],
                e_true=round(float(e[h].mean()), 3), e_true_sd=round(float(e[h].std()), 3), e_est=round(float(ee[h].mean()), 3),
                transport_c=round(float(c), 4), transport_w=round(float(w), 4),
                xs_per_delta_um_V=[round(float(cum[j]) * 1e6, 2) for j in (0, 4, 9)],
                G_controller_nominal_um_V=round(G * 1e6, 2),
                ratio_lag1=round(float(cum[0] / G), 4), frame_gain_weights=[round(float(v), 4) for v in fg],
                frame_gain=round(float(fg.sum()), 4), e_true_over_est_max=round(float(np.max(e[k] / ee[k])), 4), x_est_on_x_k_xkm1=[round(float(v), 4) for v in m[:2]],
                x_rms_um=round(float(x[h].std()) * 1e6, 3), delta_rms_mV=round(float(d[h].std()) * 1e3, 2),
                saturated_frac=round(float(np.mean(np.abs(d[h]) >= 0.1499)), 4))


if __name__ == "__main__":
    args = sys.argv[1:]
    out = window = None
    if "--window" in args:
        i = args.index("--window")
        window, args = [float(v) for v in args[i + 1].split(",")], args[:i] + args[i + 2:]
    if "--json" in args:
        i = args.index("--json")
        out, args = args[i + 1], args[:i] + args[i + 2:]
    recs = [dict(identify(r, window), window=window) for r in args]
    for r in recs:
        print(json.dumps(r))
    if out:
        with open(out, "w") as fh:
            fh.write("\n".join(json.dumps(r) for r in recs) + "\n")

"""The plant the 60 fps robust law really drives, s = G delta -> y (the frame's centroid), identified
in closed loop from a probe run with an injected multisine (s13a_probe.py --excite A), against the
design model the rows were made for (issue 16, s13-a).

Indirect closed-loop identification: the excitation r is independent of the noise, y = P s + v with
s and y both driven by r, so per harmonic of r's period (30 frames: 2, 4, .. 28 Hz)
    P(w) = sum_periods Y R* / sum_periods S R*,
unbiased by the loop (Ljung, System Identification, 2nd ed., sec. 13.5); its spread is given by the
per-period estimates.  The design: P_d(w) = k n_P(lam) / d_P(lam), lam = exp(-j w T), at the law's
mean e over the window, the rows' design latency (15.667 ms) and valve lag, k the run's true/model
gain factor (the law works in the model's s).

Usage (repository root): python scenarios/results/envelope/s13a_frf.py RUN_DIR FACTOR [--t0 T0] [--json OUT]
prints per harmonic |P / P_d| and the phase difference [deg]."""
import argparse
import json

import numpy as np

from components.control.design_plant import PlantDesign
from components.control.robust_law import plant_polynomials

T = 1.0 / 60.0
PERIOD = 30
DESIGN_LATENCY, DESIGN_TAU = T - 1e-3, 1.07409369e-4


def identify(run, factor, t0=None):
    d = np.load(f"{run}/frames.npz")
    C = {k: d["data"][:, i] for i, k in enumerate(d["cols"])}
    t, r = C["t"], C["r"]
    on = np.nonzero(r != 0.0)[0]
    start = on[0] if t0 is None else np.searchsorted(t, t0)
    start += (on[0] - start) % PERIOD          # whole periods of r from start
    n_per = (len(t) - start) // PERIOD - 1      # the last frames may be after the decision
    sl = slice(start, start + n_per * PERIOD)
    s, y, rr = C["G"][sl] * C["applied"][sl], C["xm"][sl], r[sl]
    e = float(np.mean(C["e"][sl]))
    F = lambda v: np.fft.rfft(v.reshape(n_per, PERIOD), axis=1)[:, 1:15]    # harmonics 1..14
    Y, S, R = F(y - y.mean()), F(s - s.mean()), F(rr)
    P = np.sum(Y * R.conj(), 0) / np.sum(S * R.conj(), 0)
    P_each = (Y * R.conj()) / (S * R.conj())
    nP, dP = plant_polynomials(PlantDesign(strain_rate=e, frame_period=T, latency=DESIGN_LATENCY, plant_gain=1.0,
                                           tau_valve=DESIGN_TAU, tau_hydraulic=0.0))
    f = np.arange(1, 15) * 60.0 / PERIOD
    lam = np.exp(-2j * np.pi * f * T)
    Pd = factor * np.polyval(nP[::-1], lam) / np.polyval(dP[::-1], lam)
    ratio = P / Pd
    spread = np.std(np.abs(P_each / Pd), 0) / np.sqrt(n_per)
    return dict(run=run, factor=factor, e=round(e, 3), t=[round(float(t[sl][0]), 3), round(float(t[sl][-1]), 3)],
                periods=int(n_per), f_hz=f.tolist(), mag_ratio=np.round(np.abs(ratio), 4).tolist(),
                mag_ratio_se=np.round(spread, 4).tolist(),
                phase_diff_deg=np.round(np.degrees(np.angle(ratio)), 2).tolist(),
                r_rms_mV=round(float(rr.std()) * 1e3, 2), y_rms_um=round(float(y.std()) * 1e6, 3))


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("factor", type=float)
    ap.add_argument("--t0", type=float)
    ap.add_argument("--json")
    a = ap.parse_args()
    res = identify(a.run, a.factor, a.t0)
    print(f"{res['run']}: e {res['e']} 1/s, {res['periods']} periods from {res['t'][0]} s, r {res['r_rms_mV']} mV, "
          f"y {res['y_rms_um']} um")
    for f, m, se, ph in zip(res["f_hz"], res["mag_ratio"], res["mag_ratio_se"], res["phase_diff_deg"]):
        print(f"  {f:5.1f} Hz  |P/P_d| {m:.4f} +- {se:.4f}  phase {ph:+7.2f} deg")
    if a.json:
        with open(a.json, "a") as fh:
            fh.write(json.dumps(res) + "\n")

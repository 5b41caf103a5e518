"""The plant the 60 fps robust law really drives, s = G delta -> y (the frame's centroid), identified
in closed loop from a probe run with an injected multisine (s13a_probe.py --excite A), against the
design model the rows were made for (issue 16, s13-a).

Indirect closed-loop identification: the excitation r is independent of the noise, y = P s + v with
s and y both driven by r, so per harmonic of r's period (30 frames: 2, 4, .. 28 Hz)
    P(w) = sum_periods Y R* / sum_periods S R*,
unbiased by the loop (Ljung, System Identification, 2nd ed., sec. 13.5); its spread is given by the
per-period estimates.  The design: P_d(w) = k n_P(lam) / d_P(lam), lam = exp(-j w T), at the law's
mean e over the window, the rows' design latency (15.667 ms) and valve lag, k the run's true/model
gain factor (the law works in the model's s).  The chain is split with the run's recorded truth
(results.h5 at the frame instants t_k): the valve + chip, xs(t_{k+1}) / s_k against k (the design's
stagnation point follows s within the frame), and the transport, x(t_{k+1}) / s_k against
k lam^-2 n_P / d_P at the latency of one frame (x(t_{k-1}) is what a frame of age T shows); what is
left between x and y is the camera.  ``predicted_camera_start``: |P / P_d| of the camera before
s13-a, which extrapolated the exposure start's state with the velocity there: a frame then misses
the share of the new command the design puts in its first half-exposure, -n_P[1] s_{k-1}, and has
it on the old one instead, P = P_d + k c (lam - lam^2), c = -n_P[1] (0.046 at 50 1/s).

Usage (repository root): python scenarios/results/envelope/s13a_frf.py RUN_DIR FACTOR [--t0 T0] [--json OUT]
prints per harmonic |P / P_d| and the phase difference [deg]."""
import argparse
import json

import h5py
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
    pred = np.abs(1.0 + factor * -nP[1] * (lam - lam ** 2) / Pd)
    # the chain from the recorded truth at the frame instants
    with h5py.File(f"{run}/results.h5", "r") as h5:
        th = h5["time"][:]
        idx = np.searchsorted(th, t - 1e-9)
        x_true, xs_true = (h5["signals"][k][:][idx] for k in ("transport/x", "chip/x_stagnation"))
    nxt = lambda v: np.r_[v[1:], v[-1]][sl]
    F1 = lambda v: np.fft.rfft((v - v.mean()).reshape(n_per, PERIOD), axis=1)[:, 1:15]
    P_xs = np.sum(F1(nxt(xs_true)) * R.conj(), 0) / np.sum(S * R.conj(), 0)
    P_x = np.sum(F1(nxt(x_true)) * R.conj(), 0) / np.sum(S * R.conj(), 0)
    nP1, dP1 = plant_polynomials(PlantDesign(strain_rate=e, frame_period=T, latency=T, plant_gain=1.0,
                                             tau_valve=DESIGN_TAU, tau_hydraulic=0.0))
    Pd_x = factor * np.polyval(nP1[::-1], lam) / np.polyval(dP1[::-1], lam) / lam ** 2
    spread = np.std(np.abs(P_each / Pd), 0) / np.sqrt(n_per)
    return dict(run=run, factor=factor, e=round(e, 3), t=[round(float(t[sl][0]), 3), round(float(t[sl][-1]), 3)],
                periods=int(n_per), f_hz=f.tolist(), mag_ratio=np.round(np.abs(ratio), 4).tolist(),
                mag_ratio_se=np.round(spread, 4).tolist(),
                phase_diff_deg=np.round(np.degrees(np.angle(ratio)), 2).tolist(),
                predicted_camera_start=np.round(pred, 4).tolist(),
                valve_chip_mag=np.round(np.abs(P_xs) / factor, 4).tolist(),
                transport_mag_ratio=np.round(np.abs(P_x / Pd_x), 4).tolist(),
                transport_phase_diff_deg=np.round(np.degrees(np.angle(P_x / Pd_x)), 2).tolist(),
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
    for f, m, se, ph, pc, vc, tm, tp in zip(res["f_hz"], res["mag_ratio"], res["mag_ratio_se"], res["phase_diff_deg"],
                                             res["predicted_camera_start"], res["valve_chip_mag"],
                                             res["transport_mag_ratio"], res["transport_phase_diff_deg"]):
        print(f"  {f:5.1f} Hz  s->y |P/P_d| {m:.4f} +- {se:.4f} phase {ph:+6.2f} deg (camera-start model {pc:.3f}) | "
              f"valve+chip |xs/s|/k {vc:.4f} | "
              f"s->x |P/P_d| {tm:.4f} phase {tp:+6.2f} deg")
    if a.json:
        with open(a.json, "a") as fh:
            fh.write(json.dumps(res) + "\n")

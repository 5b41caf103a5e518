"""What holding +-30 % costs in camera noise on the delayed saddle, against e T (issue 16).

Plant: the bare saddle with ZOH and one frame of latency, P = b lam^2 / (1 - a lam) in
lam = 1/z, a = exp(e T), b = -(a - 1) G (the design model at 15-1000 fps: the valve's
0.1 ms lag adds no zero outside the circle, s8_bound.py).  Controller (third order):
C = (b0 + b1 lam + b2 lam^2) / (1 + a1 lam + a2 lam^2 + a3 lam^3), loop 1 + k P C.
For each e T: minimise the position RMS under centroid noise sigma at k = 1, sigma ||T||_2
(T = PC/(1+PC), impulse response in lam), subject to stability for every k in [0.7, 1.3]
(gain interval from the closed loop's unit-circle crossings); Nelder-Mead from the
interpolating controller of the derivation (phi = c lam^2) divided by 0.7 to hold [0.7, 0.7 K],
K = 1.3/0.7 x 1.02, and from perturbations of it.  Reported: the least RMS found per
sigma (a dimensionless noise gain ||T||_2), and the same for the start.  The search is
local: its minimum is an upper bound on the least noise gain of this controller order.
Usage (repository root): python scenarios/results/envelope/s8_noise_margin.py OUT.json [eT ...]
"""
import json
import math
import sys
from pathlib import Path

import numpy as np
from numpy.polynomial import polynomial as npoly
from scipy.optimize import minimize
from scipy.signal import lfilter

from components.control.gain_margin_bound import GAIN_RATIO_30

TH = np.exp(1j * np.linspace(0.0, math.pi, 4001))


def interval(den, num):
    if not np.all(np.abs(npoly.polyroots(npoly.polyadd(den, num))) > 1.0):
        return None
    ratio = npoly.polyval(TH, den) / npoly.polyval(TH, num)
    im = ratio.imag
    cross = np.nonzero(np.sign(im[:-1]) != np.sign(im[1:]))[0]
    w = im[cross] / (im[cross] - im[cross + 1])
    ks = np.concatenate([-(ratio.real[cross] * (1 - w) + ratio.real[cross + 1] * w), -ratio.real[[0, -1]]])
    return max((k for k in ks if 0.0 < k < 1.0), default=0.0), min((k for k in ks if k > 1.0), default=math.inf)


def loop(eT, p):
    """(den, num) of 1 + k P C in lam for b = 1 (the command scale does not enter ||T||_2)."""
    den = npoly.polymul([1.0, -math.exp(eT)], [1.0, p[3], p[4], p[5]])
    return den, npoly.polymul([0.0, 0.0, 1.0], p[:3])


def noise_gain(eT, p, n=3000):
    den, num = loop(eT, p)
    iv = interval(den, num)
    if iv is None or iv[0] > 0.7 or iv[1] < 1.3:
        return math.inf
    m = max(len(den), len(num))
    a = npoly.polyadd(den, num)[:m]
    imp = np.zeros(n)
    imp[0] = 1.0
    t = lfilter(np.pad(num, (0, m - len(num))), a, imp)
    return float(math.sqrt((t ** 2).sum()))


def start(eT):
    K = 1.02 * GAIN_RATIO_30
    r = (math.sqrt(K) - 1.0) / (math.sqrt(K) + 1.0)
    c = r * math.exp(2.0 * eT)
    num = (K - 1.0) * npoly.polypow([1.0, 0.0, -c], 2) - np.array([0.0, 0.0, 4.0 * c, 0.0, 0.0])
    q, _ = npoly.polydiv(num, [1.0, -math.exp(eT)])         # C = 4 c / q holds [1, K]; / 0.7: [0.7, 0.7 K]
    return np.array([4.0 * c / (0.7 * q[0]), 0.0, 0.0, q[1] / q[0], q[2] / q[0], q[3] / q[0]]) if c < 1 else None


out = {}
rng = np.random.default_rng(1)
for eT in [float(v) for v in sys.argv[2:]] or [0.3, 0.45, 0.583, 0.7, 0.833, 0.9]:
    p0 = start(eT)
    if p0 is None:
        out[f"{eT:g}"] = dict(start=None)
        continue
    g0 = noise_gain(eT, p0)
    best = (g0, p0)
    for trial in range(4):
        x0 = best[1] * (1.0 + (0.1 * rng.standard_normal(6) if trial else 0.0))
        res = minimize(lambda p: noise_gain(eT, p), x0, method="Nelder-Mead",
                       options=dict(maxfev=1500, xatol=1e-7, fatol=1e-9))
        if res.fun < best[0]:
            best = (float(res.fun), res.x)
    den, num = loop(eT, best[1])
    out[f"{eT:g}"] = dict(noise_gain_start=g0, noise_gain_best=best[0], gain_interval=interval(den, num),
                          controller=[float(v) for v in best[1]])
    print(eT, out[f"{eT:g}"], flush=True)
Path(sys.argv[1]).write_text(json.dumps(out, indent=1) + "\n")

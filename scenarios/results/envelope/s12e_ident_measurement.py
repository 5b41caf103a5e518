import h5py, numpy as np, sys
T=1/60
for fn in sys.argv[1:]:
    f=h5py.File(fn); s=f['signals']; t=f['time'][:]
    g=lambda k: s[k][:]
    x, xe, ee, lev, ph, fnd = [g(k) for k in ('transport/x','controller/x_est','controller/strain_rate_est','controller/level','controller/phase','camera/found')]
    e = g('chip/strain_rate')
    fr = np.isclose(np.round(t/T)*T, t, atol=1e-7)
    t, x, xe, ee, lev, ph, e = [a[fr] for a in (t, x, xe, ee, lev, ph, e)]
    m = (lev == lev.max()) & (ph == 4); i0 = np.nonzero(m)[0]
    ef = np.median(ee[i0][-60:]); h = i0[np.abs(ee[i0]-ef) < 0.02*ef]; h = h[h > 2]
    # x at mid-exposure of the previous frame: t_{k-1} + 1 ms, from x_{k-1}, x_k growth (approx exp interp)
    A = np.c_[x[h], x[h-1], np.ones(len(h))]
    c = np.linalg.lstsq(A, xe[h], rcond=None)[0]
    A2 = np.c_[x[h], np.ones(len(h))]
    c2 = np.linalg.lstsq(A2, xe[h], rcond=None)[0]
    print(fn.split('/')[-2], "x_est ~ a x_k + b x_{k-1}:", np.round(c[:2], 4), "sum", round(c[:2].sum(), 4), "| x_est ~ a x_k:", round(c2[0], 4),
          "rms x", round(x[h].std()*1e6, 2))

import h5py, numpy as np, sys
T=1/60
for fn in sys.argv[1:]:
    f=h5py.File(fn); s=f['signals']; t=f['time'][:]
    g=lambda k: s[k][:]
    x, xs, e, d, ee, lev, ph = [g(k) for k in ('transport/x','chip/x_stagnation','chip/strain_rate','controller/delta','controller/strain_rate_est','controller/level','controller/phase')]
    fr = np.isclose(np.round(t/T)*T, t, atol=1e-7)
    t, x, xs, e, d, ee, lev, ph = [a[fr] for a in (t, x, xs, e, d, ee, lev, ph)]
    m = (lev == lev.max()) & (ph == 4); i0 = np.nonzero(m)[0]
    ef = np.median(ee[i0][-60:]); h = i0[np.abs(ee[i0]-ef) < 0.02*ef]; k = h[:-1]
    k = k[(k > 2) & (k + 1 < len(t))]
    dx = x[k+1]-x[k]
    A = np.c_[T*e[k]*0.5*(x[k]+x[k+1]), T*e[k]*xs[k], T*e[k]*xs[k+1]]
    a = np.linalg.lstsq(A, dx, rcond=None)[0]
    res = dx - A@a
    print(fn.split('/')[-2], "c_x", round(a[0],4), "xs weights", np.round(-a[1:]/a[0],3), "sum", round(-(a[1]+a[2])/a[0],4), "resid/rms", round(res.std()/dx.std(),4))

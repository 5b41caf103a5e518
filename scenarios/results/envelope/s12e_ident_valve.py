import h5py, numpy as np, sys
T=1/60
for fn in sys.argv[1:]:
    f=h5py.File(fn); s=f['signals']; t=f['time'][:]
    g=lambda k: s[k][:]
    x, xs, e, d, ee, lev, ph, cl, cr = [g(k) for k in ('transport/x','chip/x_stagnation','chip/strain_rate','controller/delta','controller/strain_rate_est','controller/level','controller/phase','controller/command_left','controller/command_right')]
    fr = np.isclose(np.round(t/T)*T, t, atol=1e-7)
    t, x, xs, e, d, ee, lev, ph, cl, cr = [a[fr] for a in (t, x, xs, e, d, ee, lev, ph, cl, cr)]
    m = (lev == lev.max()) & (ph == 4); i0 = np.nonzero(m)[0]
    ef = np.median(ee[i0][-60:]); h = i0[np.abs(ee[i0]-ef) < 0.02*ef]
    L = 40
    k = h[h > h[0] + L]; k = k[k + 1 < len(t)]
    # xs_{k+1} = sum_j g_j d_{k-j} + c   (d_k applied at t_k)
    A = np.c_[[d[k - j] for j in range(L)]].T
    A = np.c_[A, np.ones(len(k))]
    gcoef = np.linalg.lstsq(A, xs[k+1], rcond=None)[0]
    cum = np.cumsum(gcoef[:L]) * 1e6
    dd = cl - cr
    print(fn.split('/')[-2], "cumulative xs/delta um/V at lags 1,2,5,10,20,40:", np.round(cum[[0,1,4,9,19,39]],1),
          " (cl-cr)/delta:", np.round(np.polyfit(d[h], dd[h], 1)[0], 4), "cl+cr mean", np.round((cl+cr)[h].mean()/2,4))

import h5py, numpy as np, sys
f = h5py.File(sys.argv[1]); t = f['time'][:]; s = f['signals']
t0, t1 = float(sys.argv[2]), float(sys.argv[3])
k = np.where((np.abs(t*1000 - np.round(t*1000)) < 1e-6) & (t > t0) & (t < t1))[0]
# keep the last record at each ms
tt = np.round(t[k]*1000).astype(int); last = {}
for j, m in zip(k, tt): last[m] = j
idx = np.array([last[m] for m in sorted(last)])
d = s['controller/delta'][:][idx]; xs = s['chip/x_stagnation'][:][idx]
n = 4
X = np.column_stack([d[n - i:len(d) - i] for i in range(n)] + [np.ones(len(d) - n)])
c, *_ = np.linalg.lstsq(X, xs[n:], rcond=None)
print('xs[k] ~ sum_i c_i delta[k-i]: c_0..c_3 [um/V] =', np.round(c[:n]*1e6, 3), 'offset', c[n]*1e6)

import json, sys
def load(d): return json.load(open(d + '/summary.json'))
runs = {n: load(p) for n, p in (a.split('=') for a in sys.argv[1:])}
names = list(runs)
keys = [k for k in runs[names[0]] if k not in ('wall_time_s',)]
same = [k for k in keys if len({json.dumps(runs[n].get(k), sort_keys=True, default=str) for n in names}) == 1]
print("keys", len(keys), "identical in all", len(same))
for k in keys:
    if k in same: continue
    vals = [runs[n].get(k) for n in names]
    if all(isinstance(v, (int, float)) for v in vals):
        print(f"{k:45s}", "  ".join(f"{n}={v:.6g}" for n, v in zip(names, vals)))
    else:
        print(f"{k:45s} (non-scalar differs)")

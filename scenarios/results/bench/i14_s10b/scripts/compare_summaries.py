"""Keys of two summary.json files that differ (wall time aside), with both values.

    python compare_summaries.py BEFORE/summary.json AFTER/summary.json
"""
import json
import sys


def flat(d, prefix=""):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flat(v, prefix + k + "."))
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            for i, item in enumerate(v):
                out.update(flat(item, f"{prefix}{k}[{i}]."))
        else:
            out[prefix + k] = v
    return out


a, b = (flat(json.load(open(p))) for p in sys.argv[1:3])
same = [k for k in a if k in b and a[k] == b[k]]
print(f"{len(same)} of {len(set(a) | set(b))} keys identical")
for k in sorted(set(a) | set(b)):
    if a.get(k) != b.get(k):
        x, y = a.get(k), b.get(k)
        rel = abs(x - y) / max(abs(x), 1e-300) if isinstance(x, float) and isinstance(y, float) else None
        print(f"{k}: {x} -> {y}" + (f"  (rel {rel:.2e})" if rel is not None else ""))

# Usage (repository root): python scenarios/results/classify/refit_estimate_vs_true.py STUDY_OUT_DIR (a classify output folder with save_runs)
"""Paired refit of a classify study's saved runs: the compliance fit on the controller's online
strain-rate estimate (the product's regressor) against the true chip.strain_rate (the old one)."""
import sys, json
from pathlib import Path
import numpy as np, yaml
from cosim.results import load_results
from components.studies import classify as C

root = Path(sys.argv[1])
raw = yaml.safe_load(open("scenarios/classify_device.yaml"))
raw["components"].setdefault("transport", {}).setdefault("parameters", {})["settling_velocity"] = 0.0
table = json.load(open(root / "classify.json"))
runs = sorted(p for p in (root / "sweep" / "runs").iterdir() if p.is_dir())
out = {"est": {}, "true": {}}
rel = []
for run in runs:
    r = load_results(run / "results.h5")
    d = {c: r.frame[c].to_numpy() for c in r.frame.columns}
    d["time"] = r.frame.index.to_numpy()
    s_est = C.summarise(d, raw)
    saved = json.load(open(run / "summary.json"))
    d2 = dict(d); d2["controller.strain_rate_est"] = d["chip.strain_rate"]
    s_true = C.summarise(d2, raw)
    held = (d["controller.phase"] >= 3) & (d["controller.lost"] < 0.5)
    rel.append(np.median(np.abs(d["controller.strain_rate_est"][held] / d["chip.strain_rate"][held] - 1)))
    out["est"][run.name] = s_est; out["true"][run.name] = s_true
    for T in C.MEASUREMENT_TIMES:
        k = f"c_{int(T*1000)}ms"
        a, b = s_est[k], saved.get(k, np.nan)
        assert (np.isnan(a) and np.isnan(b)) or abs(a - b) <= 1e-12 * max(abs(b), 1e-30), (run.name, k, a, b)
print("refit with the estimate reproduces every saved summary; median |e_est/e - 1| held, per cell: "
      f"median {np.median(rel):.4f}, max {np.max(rel):.4f}")
json.dump({k: {n: {kk: v for kk, v in s.items() if kk.startswith('c_')} for n, s in m.items()} for k, m in out.items()},
          open(root / "refit.json", "w"), indent=1, default=float)
import csv
pop = {row["id"]: row["population"] for row in csv.DictReader(open(root / "sweep" / "sweep.csv"))}
for T in C.MEASUREMENT_TIMES:
    k = f"c_{int(T*1000)}ms"
    line = [f"T = {T} s"]
    for m in ("est", "true"):
        soft = [s[k] for n, s in out[m].items() if pop[n] == "soft" and np.isfinite(s[k])]
        stiff = [s[k] for n, s in out[m].items() if pop[n] != "soft" and np.isfinite(s[k])]
        lo, hi = C.auc_ci(soft, stiff)
        line.append(f"{m}: AUC {C.auc(soft, stiff):.3f} [{lo:.3f}, {hi:.3f}] ({len(soft)}+{len(stiff)})")
    dc = [out["est"][n][k] / out["true"][n][k] - 1 for n in out["est"] if np.isfinite(out["true"][n][k]) and abs(out["true"][n][k]) > 1e-6]
    line.append(f"c_est/c_true - 1: median {np.median(dc):+.4f}")
    print("; ".join(line))

r"""``cosim classify STUDY.yaml``: can the device tell a soft cell from a stiff one, and how fast?

Protocol (one full-device run per cell, scenarios/classify_device.yaml): inject, capture, hold
at the operating point, then square-wave modulate the main flow between two levels while the
camera measures the cell every frame.  Each cell is drawn from its population
(components/cell/population.py: log-normal R and G, resting asphericity D_0 at a random
orientation, sedimenting), so the study sees what a real sample would.

Per-cell estimator (:func:`compliance_fit`).  A cell with resting shape tensor
d_r = s_r (cos 2phi, sin 2phi) in the flow deforms along the outlet axis by
dD = c e (c = k f(F) eta / G, the compliance, components/cell/reduced.py) while d_r turns
(Jeffery) and its image shrinks as it sinks out of focus.  The magnitude of the measured
tensor is rotation invariant: |d| = s_r + c e cos 2theta + O(dD^2 / s_r), theta the measured
angle of the cell's long axis from x.  Over the frames k of the first T seconds of the
modulation and the hold before it (the baseline at the operating point), least squares of

    D_abs,k = s + b (t_k - <t>) + c e_k cos 2theta_k

gives c and its standard error; s absorbs D_0 (and the noise's Rayleigh offset
~sigma^2/(2 D_0) and the background's fixed pattern), b a linear drift: the defocus of a
cell sinking out of the focal plane, the one drift the model has, so the term is left out
when the camera's autofocus follows the cell (``focus_tracking``), where it would only
cost precision (e and t are correlated by the modulation), and for a neutrally buoyant cell
(``settling_velocity: 0``, a density-matched buffer), which stays in the focal plane.  The up-and-down modulation
keeps c apart from s and b.  e_k is what the device knows of the strain rate at the
frame's exposure midpoint: the controller's online estimate ``controller.strain_rate_est``
(the commanded flows through the commissioned chip model,
components/control/strain_rate_estimate.py), never the true ``chip.strain_rate``.  The score
of a cell is its c: soft cells have ~10x the compliance of stiff ones.

Classification (:func:`auc`, :func:`roc_curve`): ROC of the score between the two
populations (threshold on c, the ``positive`` population above) and its area, the
Mann-Whitney U / (n1 n2) (scipy.stats.mannwhitneyu; 0.5 = indistinguishable, 1 = separated),
with its 95 % percentile-bootstrap interval (:func:`auc_ci`), for each measurement time T.  Time per cell = capture (inject -> captured) + hold + T +
release (the cell leaves the field: ln(FOV / 1 um) / e at the operating point); cells per
hour = 3600 x (fraction of cells measured) / mean time per cell.

Study file (one-line errors naming the key, exit 2, nothing written)::

    name: classify_water_bf
    description: ...
    base: classify_device.yaml       # the one-cell device scenario (relative to this file)
    set: {components.camera.parameters.contrast: brightfield}   # the design point
    populations:
      - {name: soft, cell_type: fibroblast_cancerous, n: 20}
      - {name: stiff, cell_type: fibroblast_3T3, n: 20}
    positive: soft
    seed: 0

Runs go through cosim.sweep (the generated per-cell study ``cells.yaml`` in the output
folder, process pool or Dask, resumable).  Outputs: ``classify.json``, ``roc.png``,
``auc_vs_time.png`` and the sweep's table.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

#: measurement times T (s) after the start of the modulation: c is fitted on the hold (the
#: baseline at the operating point) and the first T seconds of the modulation
MEASUREMENT_TIMES = (1.0, 1.5, 2.0, 3.0, 4.0)
OUTPUT_KEYS = (["status", "capture_s", "hold_s", "fill_s", "release_s", "n_frames_total"]
               + [f"{k}_{int(T * 1000)}ms" for T in MEASUREMENT_TIMES for k in ("c", "c_se", "n")])


# ---- the per-cell estimator -----------------------------------------------------------------
def compliance_fit(t, D_abs, angle, e, drift: bool = True) -> tuple[float, float]:
    """(c, standard error) of D_abs = s [+ b (t - <t>)] + c e cos 2 angle (module docstring)."""
    t, D_abs, angle, e = (np.asarray(v, float) for v in (t, D_abs, angle, e))
    cols = [np.ones_like(t)] + ([t - t.mean()] if drift else []) + [e * np.cos(2 * angle)]
    X = np.column_stack(cols)
    k = X.shape[1]
    if len(t) < k + 3:
        return math.nan, math.nan
    coef, _, rank, _ = np.linalg.lstsq(X, D_abs, rcond=None)
    if rank < k:
        return math.nan, math.nan
    resid = D_abs - X @ coef
    cov = float(resid @ resid) / (len(t) - k) * np.linalg.inv(X.T @ X)
    return float(coef[-1]), float(math.sqrt(cov[-1, -1]))


def _param(raw, comp, key, unit, default):
    from cosim.units import parse_quantity
    try:
        v = raw["components"][comp]["parameters"].get(key, default)
    except (KeyError, TypeError, AttributeError):
        v = default
    return v if isinstance(v, (int, float)) else parse_quantity(str(v), unit)


def summarise(results, scenario=None) -> dict:
    """Summary hook of classify_device.yaml: the main job's summary plus the per-cell fits."""
    from components.control.supervisor import Phase
    from components.studies.hold_and_ramp_report import _get, summarise as base_summary

    out = base_summary(results, scenario)
    raw = scenario or {}
    fill = _param(raw, "controller", "fill_time", "s", 0.5)
    hold = _param(raw, "controller", "hold_time", "s", 1.0)
    fov = _param(raw, "controller", "fov_half_x", "m", 512 * 0.62e-6 / 2)
    settling = _param(raw, "transport", "settling_velocity", "m/s", math.nan)
    drift = not _param(raw, "camera", "focus_tracking", "", 0.0) and settling != 0.0
    out.update(fill_s=fill, hold_s=hold, release_s=math.nan, n_frames_total=0,
               capture_s=(out["capture_time_s"] - fill) if out.get("capture_time_s") is not None else math.nan)
    t, phase = _get(results, "time", "t"), _get(results, "controller.phase")
    lost = _get(results, "controller.lost")
    e, tm, found = _get(results, "controller.strain_rate_est"), _get(results, "camera.t_meas"), _get(results, "camera.found")
    D_abs, ang = _get(results, "camera.D_abs"), _get(results, "camera.angle_meas")
    for T in MEASUREMENT_TIMES:
        for k in ("c", "c_se"):
            out[f"{k}_{int(T * 1000)}ms"] = math.nan
        out[f"n_{int(T * 1000)}ms"] = 0
    if any(v is None for v in (t, phase, e, tm, found, D_abs, ang)):
        return out
    lost = lost if lost is not None else np.zeros_like(t)
    mod = (phase >= Phase.RAMP) & (phase <= Phase.DONE) & (lost < 0.5)
    if not mod.any():
        return out
    t0 = t[int(np.argmax(mod))]
    held = (phase >= Phase.HOLD) & (phase <= Phase.DONE) & (lost < 0.5)
    t_hold = t[int(np.argmax(held))]
    out["release_s"] = math.log(fov / 1e-6) / max(float(e[int(np.argmax(mod))]), 1e-3)
    new = np.concatenate([[True], np.diff(tm) != 0]) & held & (found > 0.5) & (tm >= t_hold)
    idx = np.flatnonzero(new)
    out["n_frames_total"] = int(len(idx))
    e_frame = np.interp(tm[idx], t, e)
    for T in MEASUREMENT_TIMES:
        sel = tm[idx] < t0 + T
        if t[-1] < t0 + T or (lost[t >= t0].max(initial=0.0) > 0.5 and t[np.argmax(lost > 0.5)] < t0 + T):
            continue                        # the run (or the hold) ended before T
        c, se = compliance_fit(tm[idx][sel], D_abs[idx][sel], ang[idx][sel], e_frame[sel], drift)
        out[f"c_{int(T * 1000)}ms"], out[f"c_se_{int(T * 1000)}ms"] = c, se
        out[f"n_{int(T * 1000)}ms"] = int(sel.sum())
    return out


# ---- ROC and AUC ------------------------------------------------------------------------------
def auc(positive, negative) -> float:
    """Area under the ROC curve: P(score of a positive > score of a negative), ties 1/2."""
    from scipy.stats import mannwhitneyu
    pos, neg = np.asarray(positive, float), np.asarray(negative, float)
    if not len(pos) or not len(neg):
        return math.nan
    return float(mannwhitneyu(pos, neg).statistic / (len(pos) * len(neg)))


def auc_ci(positive, negative, level: float = 0.95, n_resamples: int = 2000, seed: int = 0):
    """Percentile-bootstrap confidence interval (low, high) of the AUC, each population
    resampled on its own (scipy.stats.bootstrap; Efron & Tibshirani 1993, ch. 13).  A sample
    in which every pair is ordered gives (1, 1): the bootstrap cannot see beyond its sample."""
    from scipy.stats import bootstrap, mannwhitneyu
    pos, neg = np.asarray(positive, float), np.asarray(negative, float)
    if len(pos) < 2 or len(neg) < 2:
        return math.nan, math.nan

    def stat(p, n, axis=-1):
        return mannwhitneyu(p, n, axis=axis).statistic / (p.shape[axis] * n.shape[axis])

    r = bootstrap((pos, neg), stat, n_resamples=n_resamples, confidence_level=level, method="percentile",
                  vectorized=True, random_state=np.random.default_rng(seed))
    return float(r.confidence_interval.low), float(r.confidence_interval.high)


def roc_curve(positive, negative) -> tuple[np.ndarray, np.ndarray]:
    """(false-positive rate, true-positive rate) for thresholds from +inf down to -inf."""
    pos, neg = np.asarray(positive, float), np.asarray(negative, float)
    thr = np.concatenate([[np.inf], np.unique(np.concatenate([pos, neg]))[::-1]])
    return (np.array([(neg >= h).mean() for h in thr]), np.array([(pos >= h).mean() for h in thr]))


# ---- the study --------------------------------------------------------------------------------
class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Population(_Strict):
    name: str = Field(min_length=1)
    cell_type: str = Field(min_length=1)
    n: int = Field(ge=2)


class ClassifySpec(_Strict):
    name: str = Field(min_length=1)
    description: str = ""
    base: str
    set: dict[str, Any] = {}
    populations: list[Population] = Field(min_length=2, max_length=2)
    positive: str
    seed: int = 0
    save_runs: bool = False


def read_classify(path: Path) -> tuple[ClassifySpec, Path]:
    from cosim.scenario import read_yaml_mapping, validation_error
    from cosim.sweep import StudyError
    from components.cell.reduced import cell_types

    raw = read_yaml_mapping(path, "study", StudyError)
    try:
        spec = ClassifySpec.model_validate(raw)
    except ValidationError as exc:
        e = validation_error(exc)
        raise StudyError(e.path, e.value, e.message) from None
    names = [p.name for p in spec.populations]
    if spec.positive not in names or len(set(names)) != 2:
        raise StudyError("positive", spec.positive, f"must name one of two distinct populations {names}")
    for i, p in enumerate(spec.populations):
        if p.cell_type not in cell_types():
            raise StudyError(f"populations.{i}.cell_type", p.cell_type, f"unknown; known: {sorted(cell_types())}")
    base = Path(spec.base)
    base = base if base.is_absolute() else path.parent / base
    if not base.is_file():
        raise StudyError("base", spec.base, "base scenario not found (relative to the study file)")
    return spec, base.resolve()


def cells_study(spec: ClassifySpec, base: Path) -> dict:
    """The per-cell sweep study (method list): one point per sampled cell."""
    from components.cell.population import sample_cells

    # one random stream per population: raising n adds cells, keeps the first ones; the two
    # populations alternate, so an interrupted sweep has measured both alike
    drawn = [[(pop.name, 10000 * k + i, c) for i, c in enumerate(
                 sample_cells(pop.cell_type, pop.n, np.random.default_rng([spec.seed, k])))]
             for k, pop in enumerate(spec.populations)]
    rows = [d[i] for i in range(max(len(d) for d in drawn)) for d in drawn if i < len(d)]
    col = lambda f: [f(p, c) for p, _, c in rows]   # noqa: E731
    return dict(
        name=f"{spec.name}_cells", description=spec.description, base=str(base), set=dict(spec.set),
        method="list", save_runs=spec.save_runs, outputs=list(OUTPUT_KEYS),
        parameters=[
            dict(key="description", name="population", values=col(lambda p, c: p)),
            dict(key="seed", name="cell", values=[i for _, i, _ in rows],
                 also=["components.camera.parameters.seed"]),
            dict(key="components.cell.parameters.R", name="R", values=col(lambda p, c: f"{c['R'] * 1e6:.5g} um"),
                 also=["parameters.cell_radius"]),
            dict(key="components.cell.parameters.G", name="G", values=col(lambda p, c: f"{c['G']:.5g} Pa")),
            dict(key="components.cell.parameters.D_rest", name="D_rest", values=col(lambda p, c: round(c["D_rest"], 5))),
            dict(key="components.cell.parameters.angle_rest", name="angle_rest",
                 values=col(lambda p, c: round(c["angle_rest"], 5))),
            dict(key="components.transport.parameters.cell_density", name="density",
                 values=col(lambda p, c: f"{c['density']:.5g} kg/m^3")),
        ])


def evaluate(table, spec: ClassifySpec) -> dict:
    """AUC, ROC and throughput per measurement time from the per-cell table."""
    pos = table["population"] == spec.positive
    neg = ~pos
    n_cells = len(table)
    res = {"n": {spec.positive: int(pos.sum()), "other": int(neg.sum())}, "times": []}
    capture = table["capture_s"].astype(float)
    for T in MEASUREMENT_TIMES:
        c = table[f"c_{int(T * 1000)}ms"].astype(float)
        ok = np.isfinite(c)
        per_cell = capture + table["hold_s"].astype(float) + T + table["release_s"].astype(float)
        fpr, tpr = roc_curve(c[pos & ok], c[neg & ok])
        mean_time = float(np.nanmean(per_cell[np.isfinite(capture)])) if np.isfinite(capture).any() else math.nan
        frac = float(ok.mean()) if n_cells else 0.0
        res["times"].append(dict(
            T_s=T, auc=auc(c[pos & ok], c[neg & ok]), auc_ci95=auc_ci(c[pos & ok], c[neg & ok]),
            measured_fraction=frac,
            n_measured={spec.positive: int((pos & ok).sum()), "other": int((neg & ok).sum())},
            seconds_per_cell=mean_time, cells_per_hour=3600.0 * frac / mean_time if mean_time > 0 else 0.0,
            median_c={spec.positive: float(np.nanmedian(c[pos])) if (pos & ok).any() else math.nan,
                      "other": float(np.nanmedian(c[neg])) if (neg & ok).any() else math.nan},
            median_c_se=float(np.nanmedian(table[f"c_se_{int(T * 1000)}ms"].astype(float)[ok])) if ok.any() else math.nan,
            roc={"fpr": fpr.tolist(), "tpr": tpr.tolist()}))
    return res


def plot(res: dict, spec: ClassifySpec, out: Path) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(5.2, 5))
    for r in res["times"]:
        if r["n_measured"][spec.positive] and r["n_measured"]["other"]:
            ax.plot(r["roc"]["fpr"], r["roc"]["tpr"], drawstyle="steps-post",
                    label=f"T = {r['T_s']:g} s: AUC {r['auc']:.3f} "
                          f"[{r['auc_ci95'][0]:.3f}, {r['auc_ci95'][1]:.3f}]")
    ax.plot([0, 1], [0, 1], "k:", lw=0.8)
    ax.set_xlabel("false-positive rate (other called " + spec.positive + ")")
    ax.set_ylabel("true-positive rate")
    ax.set_title(f"{spec.name}: ROC of the compliance dD/de", fontsize=9)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    p1 = out / "roc.png"
    fig.savefig(p1, dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    rows = [r for r in res["times"] if math.isfinite(r["auc"])]
    ax.errorbar([r["seconds_per_cell"] for r in rows], [r["auc"] for r in rows], fmt="o-", capsize=3,
                yerr=[[r["auc"] - r["auc_ci95"][0] for r in rows], [r["auc_ci95"][1] - r["auc"] for r in rows]],
                label="AUC, 95 % bootstrap interval")
    for r in rows:
        ax.annotate(f"T={r['T_s']:g} s", (r["seconds_per_cell"], r["auc"]), fontsize=7,
                    textcoords="offset points", xytext=(4, -10))
    ax.axhline(0.95, color="r", lw=0.8, ls="--", label="AUC 0.95")
    ax.axvline(10.0, color="r", lw=0.8, ls=":", label="10 s per cell")
    ax.set_xlabel("seconds per cell (capture + hold + T + release)")
    ax.set_ylabel("AUC")
    ax.set_ylim(0.4, 1.02)
    ax.legend(fontsize=8)
    ax.set_title(f"{spec.name}: AUC against time per cell", fontsize=9)
    fig.tight_layout()
    p2 = out / "auc_vs_time.png"
    fig.savefig(p2, dpi=110)
    plt.close(fig)
    return [p1, p2]


def run_classify(path, out=None, workers: int = 1, scheduler: str | None = None, progress: bool = True):
    from cosim.sweep import run_study

    path = Path(path)
    spec, base = read_classify(path)
    out = Path(out) if out else Path("results") / "classify" / spec.name
    study = cells_study(spec, base)
    out.mkdir(parents=True, exist_ok=True)
    study_file = out / "cells.yaml"
    study_file.write_text(yaml.safe_dump(study, sort_keys=False))
    table, _, _ = run_study(study_file, out / "sweep", workers, scheduler, progress=progress, plots=False)
    res = evaluate(table, spec)
    res.update(study=str(path), name=spec.name, failed_runs=int((table["status"] != "ok").sum()),
               cells_lost=int((table["summary_status"] == "lost").sum()) if "summary_status" in table else None)
    (out / "classify.json").write_text(json.dumps(res, indent=1, default=float) + "\n")
    plot(res, spec, out)
    return res, out


def _main(args) -> int:
    from cosim.scenario import ScenarioError
    try:
        res, out = run_classify(args.study, args.out, args.workers, args.scheduler, progress=not args.quiet)
    except ScenarioError as exc:
        print(f"cosim classify: error: {exc}", file=sys.stderr)
        return 2
    print(f"classify {res['name']}: {res['n']} cells, {res['failed_runs']} runs failed, "
          f"{res['cells_lost']} cells lost")
    for r in res["times"]:
        print(f"  T = {r['T_s']:5.2f} s: AUC {r['auc']:.3f} (95 % CI {r['auc_ci95'][0]:.3f}-{r['auc_ci95'][1]:.3f})  measured {r['measured_fraction']:.2f}  "
              f"{r['seconds_per_cell']:.2f} s/cell  {r['cells_per_hour']:.0f} cells/h  "
              f"median c {r['median_c']}  (s.e. {r['median_c_se']:.3g})")
    print(f"results: {out / 'classify.json'}, {out / 'roc.png'}, {out / 'auc_vs_time.png'}")
    return 0


def register_cli(subparsers) -> None:
    p = subparsers.add_parser("classify", help="soft vs stiff cells through the full device: ROC, AUC, cells/h",
                              description="Populations of two cell types, one full-device run per cell "
                                          "(capture, hold, flow modulation); ROC/AUC of the fitted "
                                          "compliance against the measurement time per cell.")
    p.add_argument("study", help="classify study YAML")
    p.add_argument("--out", help="output folder (default results/classify/<name>)")
    p.add_argument("--workers", type=int, default=1, help="local worker processes")
    p.add_argument("--scheduler", help="Dask distributed scheduler address")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_main)

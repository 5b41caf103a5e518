"""cProfile of the controller's per-frame path, before and after in one process (each variant's
`components` imported in turn), on record.py's recording: cumulative seconds of the parts per
781 frames, as a markdown table (profiled times: the profiler's own cost inflates call-heavy code).

    python profile_table.py BEFORE_ROOT AFTER_ROOT RECORDING.pkl
"""
import cProfile
import os
import pickle
import pstats
import sys

before_root, after_root, rec_path = sys.argv[1:4]
rec = pickle.load(open(rec_path, "rb"))["controller"]
PARTS = [("sample (whole frame)", "controller.py", "sample"),
         ("e estimate (advance)", "strain_rate_estimate.py", "advance"),
         ("tracker step", "tracker.py", "step"),
         ("tracker: new models (_models_at)", "tracker.py", "_models_at"),
         ("tracker: predict", "tracker.py", "predict"),
         ("tracker: update", "tracker.py", "update"),
         ("law (_law)", "controller.py", "_law"),
         ("law: lqg gain (_lqg, DARE per 2 % of e)", "controller.py", "_lqg"),
         ("law: predictor (propagate)", "tracker.py", "propagate"),
         ("supervisor step", "supervisor.py", "step"),
         ("output packing (_write_outputs)", "controller.py", "_write_outputs")]


def load(root):
    for name in [m for m in sys.modules if m == "components" or m.startswith("components.")]:
        del sys.modules[name]
    sys.path[:] = [root] + [p for p in sys.path if p not in (before_root, after_root)]
    from components.control.controller import TrackerController
    return TrackerController


def profile(cls):
    comp = cls(*rec["init"][0], **rec["init"][1])
    pr = cProfile.Profile()
    for t_k, u, du, t in rec["frames"]:
        comp.t = t
        comp.du[:] = du
        pr.enable()
        comp.sample(t_k, u.copy())
        pr.disable()
    stats = pstats.Stats(pr).stats
    out = {}
    for label, fname, func in PARTS:
        out[label] = sum(v[3] for (f, _, fn), v in stats.items() if f.endswith(fname) and fn == func)
    return out


res = {v: profile(load(r)) for v, r in (("before", before_root), ("after", after_root))}
print(f"cProfile, {len(rec['frames'])} frames, cumulative s (load {os.getloadavg()[0]:.1f})\n")
print("| part | before | after | ratio |\n|---|---|---|---|")
for label, _, _ in PARTS:
    b, a = res["before"][label], res["after"][label]
    print(f"| {label} | {b:.3f} | {a:.3f} | {b / a if a else float('nan'):.2f} |")

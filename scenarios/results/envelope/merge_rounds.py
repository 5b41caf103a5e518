"""Merge `cosim envelope` rounds into one envelope.json (+ .png), per frame rate and law.

Each round is a bracketed trisection (``--bracket LO,HI``) writing its own envelope.json;
this joins their tested points and takes e_max = the highest point held in every gain case
of the first round's ``gain_factors`` with no lost point below it (lost: any case that ran
was lost, so a point where the 0.7 case alone ran and lost counts), the bracket up to the
lowest lost point above it, and the RMS at half the envelope from the round whose own e_max
it is (else the first that ran one); the theoretical bounds of every round.  A point run
with fewer gain cases (``--gain-factors 1.0``: the nominal gain only) counts only for the
nominal-gain envelope; a law with no such point has e_max null.
Usage (repository root):
python scenarios/results/envelope/merge_rounds.py OUT_DIR ROUND.json [ROUND.json ...]
"""
import json
import sys
from pathlib import Path

from components.control.envelope import case_held, nominal_max, plot, row_rank

out, rounds = Path(sys.argv[1]), [json.loads(Path(p).read_text()) for p in sys.argv[2:]]
merged = dict(rounds[0], fps={}, rounds=sys.argv[2:],
              bounds={k: v for r in rounds for k, v in (r.get("bounds") or {}).items()})
for fps in sorted({f for r in rounds for f in r["fps"]}, key=float):
    laws = {}
    for law in sorted({law for r in rounds for law in r["fps"].get(fps, {}).get("laws", {})}):
        entries = [r["fps"][fps]["laws"][law] for r in rounds if law in r["fps"].get(fps, {}).get("laws", {})]
        points = sorted((p for e in entries for p in e["points"]), key=lambda p: p["e_per_s"])
        full = [p for p in points if set(merged["gain_factors"]) <= {c["gain_factor"] for c in p["cases"]}]
        # lost: a case that ran was lost (a point whose other cases did not run yet counts too)
        lost = [p["e_per_s"] for p in points
                if any(not case_held(c, p.get("steps") or merged["steps"]) for c in p["cases"])]
        held = [p for p in full if p["held"] and (not lost or p["e_per_s"] < min(lost))]
        best = held[-1] if held else None
        above = [e for e in lost if best is None or e > best["e_per_s"]]
        # the half run of the round whose own e_max is the merged one (it ran at half of it)
        halves = [e for e in entries if e.get("rms_half_um") is not None]
        half = next((e["rms_half_um"] for e in halves if best and e["e_max_per_s"] == best["e_per_s"]),
                    halves[0]["rms_half_um"] if halves else None)
        laws[law] = dict(e_max_per_s=best["e_per_s"] if best else None,
                         bracket_per_s=[best["e_per_s"] if best else None, min(above) if above else None],
                         e_max_nominal_gain_per_s=nominal_max(points, merged["steps"]),
                         measured_e_per_s=best["cases"][0]["highest_strain_rate_held_per_s"] if best else None,
                         rms_um=best["cases"][0]["position_error_rms_um"] if best else None,
                         rms_half_um=half, points=points)
    top = max(laws, key=lambda k: row_rank(laws[k]))
    merged["fps"][fps] = dict(laws=laws, law=top, e_max_per_s=laws[top]["e_max_per_s"],
                              rms_um=laws[top]["rms_um"], rms_half_um=laws[top]["rms_half_um"])
out.mkdir(parents=True, exist_ok=True)
(out / "envelope.json").write_text(json.dumps(merged, indent=1) + "\n")
plot(merged, out / "envelope.png")
print(json.dumps({k: {kk: vv for kk, vv in v["laws"][v["law"]].items() if kk != "points"} for k, v in merged["fps"].items()}))

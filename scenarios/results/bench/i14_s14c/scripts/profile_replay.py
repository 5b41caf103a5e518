"""cProfile of the controller over a replay of the main job's recorded controller inputs
(record.py of i14_s9c), frame 0 (the e model's start) included; prints the top functions.

    python profile_replay.py RECORDING.pkl ROOT [N_TOP] [SORT]
"""
import cProfile
import pickle
import pstats
import sys

rec = pickle.load(open(sys.argv[1], "rb"))["controller"]
sys.path.insert(0, sys.argv[2])
from components.control.controller import TrackerController  # noqa: E402

n_top = int(sys.argv[3]) if len(sys.argv) > 3 else 40
sort = sys.argv[4] if len(sys.argv) > 4 else "tottime"
prof = cProfile.Profile()
prof.enable()
comp = TrackerController(*rec["init"][0], **rec["init"][1])
prof.disable()
setup = pstats.Stats(prof).total_tt
prof = cProfile.Profile()
prof.enable()
for t_k, u, du, t in rec["frames"]:
    comp.t = t
    comp.du[:] = du
    comp.sample(t_k, u.copy())
prof.disable()
print(f"setup (profiled) {setup:.3f} s")
pstats.Stats(prof).sort_stats(sort).print_stats(n_top)

"""cProfile of the controller over a replay of session 9's record.py recording (the main job's
controller inputs, open loop), frames 1-780; the functions with the most cumulative time.

    python profile_frames.py RECORDING.pkl ROOT [N]   # ROOT: the tree whose components is imported
"""
import cProfile
import pickle
import pstats
import sys

sys.path.insert(0, sys.argv[2])
from components.control.controller import TrackerController  # noqa: E402

rec = pickle.load(open(sys.argv[1], "rb"))["controller"]
comp = TrackerController(*rec["init"][0], **rec["init"][1])
frames = rec["frames"]
t_k, u, du, t = frames[0]
comp.t, comp.du[:] = t, du
comp.sample(t_k, u.copy())
prof = cProfile.Profile()
prof.enable()
for t_k, u, du, t in frames[1:]:
    comp.t = t
    comp.du[:] = du
    comp.sample(t_k, u.copy())
prof.disable()
pstats.Stats(prof).sort_stats("cumulative").print_stats(int(sys.argv[3]) if len(sys.argv) > 3 else 45)

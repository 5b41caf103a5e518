"""cProfile of the controller's or the camera's per-frame path on a recording of record.py.

    python profile_replay.py RECORDING.pkl WHICH [N_LINES] [ROOT]

ROOT: the tree whose `components` is imported (first on sys.path); default the installed one.
"""
import cProfile
import pickle
import pstats
import sys

which = sys.argv[2]
if len(sys.argv) > 4:
    sys.path.insert(0, sys.argv[4])
with open(sys.argv[1], "rb") as fh:
    rec = pickle.load(fh)[which]
if which == "controller":
    from components.control.controller import TrackerController as cls
else:
    from components.camera.camera import Camera as cls
comp = cls(*rec["init"][0], **rec["init"][1])
pr = cProfile.Profile()
for t_k, u, du, t in rec["frames"]:
    comp.t = t
    comp.du[:] = du
    pr.enable()
    comp.sample(t_k, u.copy())
    pr.disable()
    if which == "camera":
        comp.queue.popleft()
pstats.Stats(pr).sort_stats("tottime").print_stats(int(sys.argv[3]) if len(sys.argv) > 3 else 40)

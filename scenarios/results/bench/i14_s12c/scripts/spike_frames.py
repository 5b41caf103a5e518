"""What the main job's slowest camera frames spend (a recording of i14_s9c/scripts/record.py):
the frames KS replayed after the frames before them, each with cProfile, its top entries printed.

    python spike_frames.py RECORDING.pkl K1 K2 ...
"""
import cProfile
import pickle
import pstats
import sys
import time

from components.camera.camera import Camera

rec = pickle.load(open(sys.argv[1], "rb"))["camera"]
ks = sorted(int(k) for k in sys.argv[2:])
cam = Camera(*rec["init"][0], **rec["init"][1])
for k, (t_k, u, du, t) in enumerate(rec["frames"][:ks[-1] + 1]):
    cam.t = t
    cam.du[:] = du
    if k in ks:
        c0 = time.process_time()
        pr = cProfile.Profile()
        pr.enable()
    cam.sample(t_k, u.copy())
    if k in ks:
        pr.disable()
        print(f"frame {k}: {1e3 * (time.process_time() - c0):.1f} ms CPU (profiled)")
        pstats.Stats(pr).sort_stats("tottime").print_stats(8)
    cam.queue.popleft()

"""In-window rendered frames (a 5 um cell near the centre, main-job camera), before / after in one
process, 6 alternating blocks of 50 frames; counts the analysis passes per frame (1 = no fallback).

    python ab_window_frames.py BEFORE_ROOT AFTER_ROOT
"""
import sys
import time

import numpy as np

before_root, after_root = sys.argv[1], sys.argv[2]
def load(root):
    for name in [m for m in sys.modules if m == "components" or m.startswith("components.")]:
        del sys.modules[name]
    sys.path[:] = [root] + [p for p in sys.path if p not in (before_root, after_root)]
    from components.camera.camera import Camera
    from components.camera.noise_model import axes_for
    import components.camera.image_analysis as ia
    return Camera, axes_for, ia
cams={}
for v,root in (('before', before_root), ('after', after_root)):
    Camera, axes_for, ia = load(root)
    c=Camera("camera", camera="bench_60fps", fidelity='render', seed=2, roi_width=256, roi_height=240)
    calls=[0]
    orig=ia._analyse
    def counted(*a, _o=orig, _c=calls, **k):
        _c[0]+=1; return _o(*a, **k)
    ia._analyse=counted
    cams[v]=(c,calls)
a,b=axes_for(0.03,5e-6)
kk={v:0 for v in cams}
def run(v,n):
    c,_=cams[v]
    for k in range(kk[v],kk[v]+n):
        x, y = 1e-6*np.sin(0.1*k), 0.5e-6*np.cos(0.07*k)
        c.set_inputs({"x": x, "y": y, "a": a, "b": b, "angle": 0.0, "vx": 6e-6*np.cos(0.1*k), "vy": 0.0})
        c.sample(k*c.sample_period, c.u.copy()); c.queue.popleft()
    kk[v]+=n
for v in cams: run(v,5)
for v in cams: cams[v][1][0]=0
cpu={v:[] for v in cams}
for blk in range(6):
    for v in (('before','after') if blk%2==0 else ('after','before')):
        c0=time.process_time(); run(v,50); cpu[v].append(1e3*(time.process_time()-c0)/50)
for v in cams: print(v, [round(x,2) for x in cpu[v]], 'analyse calls per frame', cams[v][1][0]/300)

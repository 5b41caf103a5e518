"""CPU of the parts of the rendered camera's window frames on a recording of the main job
(i14_s9c/scripts/record.py): each part's calls timed by wrapping it (process_time), the frames
with a window (the last frame found a cell) in all.

    python frame_parts.py RECORDING.pkl
"""
import collections
import pickle
import sys
import time

from components.camera import compiled_frame as cf, compiled_analysis as ca, image_analysis as ia, render
from components.camera import camera as cm
rec=pickle.load(open(sys.argv[1],'rb'))['camera']
acc=collections.defaultdict(float); cnt=collections.Counter()
def wrap(mod,name,key):
    orig=getattr(mod,name)
    def f(*a,**k):
        c=time.process_time(); out=orig(*a,**k); acc[key]+=time.process_time()-c; cnt[key]+=1; return out
    setattr(mod,name,f)
wrap(cf,'window_frame','cf.window_frame(py+C)')
wrap(ca,'window_stages','ca.window_stages(py+C)')
wrap(ia,'_boundary_measurement','ia._boundary_measurement')
orig_ana=cm.analyse
def ana(*a,**k):
    c=time.process_time(); out=orig_ana(*a,**k); acc['analyse total']+=time.process_time()-c; cnt['analyse total']+=1; return out
cm.analyse=ana
orig_wf=render.Renderer.window_frame
def wf(self,*a,**k):
    c=time.process_time(); out=orig_wf(self,*a,**k); acc['Renderer.window_frame']+=time.process_time()-c; cnt['Renderer.window_frame']+=1; return out
render.Renderer.window_frame=wf
cam=cm.Camera(*rec['init'][0],**rec['init'][1])
tot=0; nwin=0
for t_k,u,du,t in rec['frames']:
    win = cam.last_measurement is not None and cam.last_measurement.found
    cam.t=t; cam.du[:]=du
    c=time.process_time(); cam.sample(t_k,u.copy()); d=time.process_time()-c
    if win: tot+=d; nwin+=1
    cam.queue.popleft()
print("window frames",nwin,"ms per frame",1e3*tot/nwin)
for k in acc: print(f"{k:35s} {1e3*acc[k]/cnt[k]:.3f} ms x {cnt[k]}")

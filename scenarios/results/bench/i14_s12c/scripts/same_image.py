"""The measurement on the same image, old analysis against new: the main job's recorded camera
inputs replayed with the new camera (AFTER_ROOT, frames kept complete), and every frame the camera
analyses also analysed, with the same arguments, by the old code's ``analyse`` (BEFORE_ROOT).
Prints the frames compared, whether found / status agree, and the largest difference of centre x,
y, signed D and the radius sqrt(a b) (px) relative to their range; a JSON of it.

    python same_image.py BEFORE_ROOT AFTER_ROOT RECORDING.pkl OUT.json
"""
import json
import math
import pickle
import sys

before_root, after_root, rec_path, out_path = sys.argv[1:5]


def load(root):
    for name in [m for m in sys.modules if m == "components" or m.startswith("components.")]:
        del sys.modules[name]
    sys.path[:] = [root] + [p for p in sys.path if p not in (before_root, after_root)]
    from components.camera import camera, image_analysis
    return camera, image_analysis


_, old_analysis = load(before_root)
old_analyse = old_analysis.analyse
camera, _ = load(after_root)
rec = pickle.load(open(rec_path, "rb"))["camera"]
pairs = []
new_analyse = camera.analyse


def both(frame, *args, **kwargs):
    m_new = new_analyse(frame, *args, **kwargs)
    m_old = old_analyse(frame.copy(), *args, **{k: v for k, v in kwargs.items() if k != "complete"})
    pairs.append((m_old, m_new))
    return m_new


camera.analyse = both
args, kwargs = rec["init"]
cam = camera.Camera(*args, **{**kwargs, "keep_last": 1.0})      # kept frames are made complete
for t_k, u, du, t in rec["frames"]:
    cam.t = t
    cam.du[:] = du
    cam.sample(t_k, u.copy())
    cam.queue.popleft()
keys = {"x": lambda m: m.x, "y": lambda m: m.y, "D_x": lambda m: m.D_x, "radius": lambda m: math.sqrt(m.a * m.b)}
found = [(a, b) for a, b in pairs if a.found and b.found]
res = {"frames_analysed": len(pairs), "found_old": sum(a.found for a, _ in pairs), "found_new": sum(b.found for _, b in pairs),
       "same_status": all(a.status == b.status for a, b in pairs),
       "same_level_area": all((a.level == b.level or (math.isnan(a.level) and math.isnan(b.level))) and a.area == b.area
                              for a, b in pairs)}
for k, f in keys.items():
    vals = [f(a) for a, _ in found]
    scale = max(abs(v) for v in vals)
    res[f"max_rel_diff_{k}"] = max(abs(f(a) - f(b)) for a, b in found) / scale
    res[f"bit_equal_{k}"] = all(f(a) == f(b) for a, b in found)
json.dump(res, open(out_path, "w"), indent=1)
print(json.dumps(res))

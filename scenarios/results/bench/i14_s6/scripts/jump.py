import sys; sys.path.insert(0, "tests")
from test_camera_window_noise import _sample, Camera, axes_for
a, b = axes_for(0.05, 5e-6)
for px in (20, 40, 60, 80):
    cam = Camera("cam", camera="bench_60fps", contrast="brightfield", seed=1, keep_last=1)
    first = _sample(cam, 0, 0.0, a, b)
    second = _sample(cam, 1, px * cam.renderer.p, a, b)
    print(px, cam.renderer.p, cam.renderer.sensor.width, first is not None, None if second is None else second["x_meas"] / cam.renderer.p, cam.last_measurement.reason if hasattr(cam.last_measurement, "reason") else "")

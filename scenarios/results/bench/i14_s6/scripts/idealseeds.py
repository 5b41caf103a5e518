import sys; sys.path.insert(0, "tests")
from test_camera import _camera_errors
import numpy as np
ms = [_camera_errors("ideal", "brightfield", 0.1, 500, seed=s)[:, 2].mean() for s in range(4, 12)]
print(np.round(ms, 6), "mean", np.mean(ms), "s.e.", np.std(ms, ddof=1) / np.sqrt(len(ms)))

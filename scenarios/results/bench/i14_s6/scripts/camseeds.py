import sys; sys.path.insert(0, "tests")
from test_camera import _camera_errors
import numpy as np
ms = []
for seed in range(10, 16):
    r = _camera_errors("render", "brightfield", 0.1, 100, seed=seed)
    ms.append(r[:, 2].mean()); print(seed, r[:, 2].mean(), r[:, 2].std(), flush=True)
print("mean of means", np.mean(ms), "s.e.", np.std(ms, ddof=1) / np.sqrt(len(ms)))

"""The camera before s13-a (the isolation ``camera_start`` of s13a_probe.py, and the bench's
camera-event cost in scenarios/results/bench/i14_s13/camera_event_cost.py): sampled at the
exposure START k T (``sample_offset`` 0), the midpoint state extrapolated as x(k T) + v(k T)
t_exp / 2 with the velocity at k T, which misses the command issued at k T.  ``patch()`` puts it
in place of the camera's."""
import numpy as np

from components.camera import camera as cam_mod

_setup, _sample = cam_mod.Camera.setup, cam_mod.Camera.sample


def setup(self):
    _setup(self)
    self.sample_offset = 0.0


def sample(self, t_k, u):
    u = np.array(u, float)
    vx, vy = (u[6], u[7]) if (u[6] != 0.0 or u[7] != 0.0) else (self.du[0], self.du[1])
    u[0] += vx * 0.5 * self.exposure
    u[1] += vy * 0.5 * self.exposure
    return _sample(self, t_k, u)


def patch():
    cam_mod.Camera.setup, cam_mod.Camera.sample = setup, sample

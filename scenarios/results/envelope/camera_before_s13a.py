"""The camera before s13-a (the isolation ``camera_start`` of s13a_probe.py, and the bench's
camera-event cost in scenarios/results/bench/i14_s13/camera_event_cost.py): sampled at the
exposure START k T, the midpoint state extrapolated as x(k T) + v(k T) t_exp / 2 with the velocity
at k T, which misses the command issued at k T.  ``patch()`` puts it in place of the camera's."""
import math

import numpy as np

from components.camera import camera as cam_mod


def camera_do_step(self, t, dt):
    """Camera._do_step before s13-a (isolation camera_start): sampled at k T, the state passed on
    extrapolated by v t_exp / 2 with the velocity at k T."""
    T, h = self.sample_period, 0.5 * self.exposure
    eps = 1e-9 * T
    k = math.ceil((t - eps) / T)
    while k * T < t + dt - eps:
        u = np.array(self.input_at(k * T - t), float)
        vx, vy = (u[6], u[7]) if (u[6] != 0.0 or u[7] != 0.0) else (self.du[0], self.du[1])
        u[0] += vx * h
        u[1] += vy * h
        self.sample(k * T, u)
        k += 1
    while self.queue and self.queue[0][0] <= t + dt + eps:
        _, t_mid, meas = self.queue.popleft()
        self._out["t_meas"] = t_mid
        if meas is None:
            self._out["found"] = 0.0
        else:
            self._out.update(meas)
            self._out["found"] = 1.0


def camera_next_event(self, t):
    T = self.sample_period
    nxt = (math.floor(t / T + 1e-9) + 1) * T
    if self.queue and self.queue[0][0] > t:
        nxt = min(nxt, self.queue[0][0])
    return nxt


def patch():
    cam_mod.Camera._do_step, cam_mod.Camera.next_event_time = camera_do_step, camera_next_event

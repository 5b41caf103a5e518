"""The cell's centre by a weighted least-squares fit of the camera's own image model to the frame.

Why: the contour centre (image_analysis: Gaussian denoising, half-level iso-contour, ellipse
fit) uses only the boundary's position, after a filter that correlates the noise of ~60 pixels
per boundary point.  At the 60 fps fluorescent hold (40x / 0.6, 2 ms, 5 um cell, 8-bit ADC at
78 e-/DN) its per-frame centre noise is ~1.6x the Cramer-Rao bound of the image model
(scenarios/results/measurement/s11e_centre_noise.md).  The fit below uses every pixel the cell
lights with its own weight.

Model (in DN, on the pixels of the cell's patch, Renderer._patch):

    mu(x, y, A) = B + A w M(x, y),   M = C_px(x - x_c, y - y_c; a, b, angle, rho)

with B the camera's background frame (mean of its cell-free frames), C_px the renderer's
pixel-integrated, PSF-blurred stain (render.CellProfile: the same image formation that makes
the frames, so the optics are taken as calibrated: PSF, pixel size, stain profile), w the
flat field (fluorescent: the illumination I(r); brightfield: B - offset, the transmitted light
the cell absorbs a fraction of) and A a free amplitude (the cell's brightness or absorption
is not assumed known).  The shape (a, b, angle) and defocus are held at the values the caller
passes (the contour's, radius gain-corrected): for a centro-symmetric shape a shape error
moves the fitted centre only through the noise, not on average (tested at several radii and
sub-pixel positions).  Motion blur is not modelled: the held cell moves < 0.2 px in an
exposure, symmetric about the exposure midpoint, so it does not bias the centre.

Estimator: Gauss-Newton on (A, A dx, A dy) with the model linearised at the current centre,
its derivatives those of the profile's cubic spline (exact for the spline; tested against central
differences), weights 1 / var, var = (mu - offset) / g + sigma_read^2 / g^2 + 1/12 DN^2 (shot,
read and quantisation noise of the pixel at the current model, Renderer.digitise): for
Gaussian noise this is the maximum-likelihood estimate, whose covariance reaches the bound.
From the contour's centre (already within ~0.1 px) the steps fall ~10x per iteration: 2-4
iterations reach a step below 1e-3 px (0.6 nm, against ~25 nm of noise).

The shape the profile is made for is an exponential mean (weight ``shape_weight`` per frame,
0.05: ~20 frames) of the passed shapes, as the tensor R diag(a^2, b^2) R' (an angle of a nearly
round cell is noise: averaging angles would not do); the mean starts at the first shape and
after :meth:`CentreFitter.reset` (the camera's cell not found).  The profile is cached here (not
in the renderer, whose cache follows the true shape) and rebuilt when the mean shape moves its
boundary by more than ``shape_tolerance`` px.  Without the mean, the per-frame noise of the
contour's shape (a nearly round cell's angle above all) rebuilt the profile on 295 of 300
frames of a held D = 0.02 cell (25 ms a frame against the contour's 2.5 ms); with it (weight 0.05,
0.15 px) once, 5.0 ms a frame.  A shape 0.15 px off moves the fitted centre only through the
noise (a centro-symmetric model of a centro-symmetric cell), tested.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from components.camera.render import CellProfile, CellState, Renderer, _bspline_weights

STEP_PX = 0.01          # finite-difference step of the bound's derivatives (px)


def _bspline_slopes(f: float) -> np.ndarray:
    """d/df of render._bspline_weights (cubic B-spline, coefficients i - 1 .. i + 2 at i + f)."""
    g = 1.0 - f
    return np.array([-0.5 * g * g, 1.5 * f * f - 2.0 * f, -1.5 * f * f + f + 0.5, 0.5 * f * f])


@dataclass
class CentreFit:
    """Result of :meth:`CentreFitter.fit` (pixel coordinates: col, row)."""

    col: float
    row: float
    amplitude: float
    iterations: int
    converged: bool


class CentreFitter:
    """Weighted least-squares centre of the cell in frames of ``renderer`` (module docstring)."""

    def __init__(self, renderer: Renderer, shape_tolerance: float = 0.15, max_iter: int = 6,
                 tol_px: float = 1e-3, shape_weight: float = 0.05):
        self.r = renderer
        self.shape_tolerance = shape_tolerance
        self.shape_weight = shape_weight
        self._tensor: np.ndarray | None = None
        self.max_iter = max_iter
        self.tol_px = tol_px
        self._profile: CellProfile | None = None
        self.profiles_built = 0

    def reset(self):
        """Forget the mean shape (a new cell)."""
        self._tensor = None

    def _mean_shape(self, a: float, b: float, angle: float) -> tuple[float, float, float]:
        """(a, b, angle) of the exponential mean of the shape tensors, this shape included."""
        c, s = math.cos(angle), math.sin(angle)
        R = np.array([[c, -s], [s, c]])
        S = R @ np.diag([a * a, b * b]) @ R.T
        self._tensor = S if self._tensor is None else self._tensor + self.shape_weight * (S - self._tensor)
        w, V = np.linalg.eigh(self._tensor)
        return math.sqrt(w[1]), math.sqrt(w[0]), math.atan2(V[1, 1], V[0, 1])

    def _profile_for(self, cell: CellState, rho: float) -> CellProfile:
        prof = self._profile
        if prof is None or prof.boundary_shift(cell, rho) > self.shape_tolerance * self.r.p:
            prof = self._profile = CellProfile(self.r, cell, rho)
            self.profiles_built += 1
        return prof

    def _maps(self, prof: CellProfile, x: float, y: float, bounds):
        """The profile's C_px and its derivatives by the cell centre's x and y (per m) on the
        patch rows r0..r1-1, columns c0..c1-1, at rest: CellProfile.evaluate's cubic B-spline
        with its weights and their derivatives in one pass over the coefficients (None if the
        patch leaves the profile's grid)."""
        r = self.r
        r0, r1, c0, c1 = bounds
        tw = -(r.yc[r0] - y) / prof.h + prof.K        # node coordinates of the first pixel centre
        tu = (r.xc[c0] - x) / prof.h + prof.K          # (rows: offset -y, columns: offset +x)
        iw, iu = math.floor(tw), math.floor(tu)
        fw, fu = tw - iw, tu - iu
        bw, bu = np.array(_bspline_weights(fw)), np.array(_bspline_weights(fu))
        dbw, dbu = _bspline_slopes(fw), _bspline_slopes(fu)
        # d tu / dx = -1 / h, d tw / dy = +1 / h
        kernels = np.stack([np.outer(bw, bu), np.outer(bw, dbu) * (-1.0 / prof.h), np.outer(dbw, bu) / prof.h])
        s, nr, nc = prof.s, r1 - r0, c1 - c0
        w0, u0 = iw - 1, iu - 1
        N0, N1 = prof.coef.shape
        if w0 < 0 or u0 < 0 or w0 + 4 + s * (nr - 1) > N0 or u0 + 4 + s * (nc - 1) > N1:
            return None
        c = prof.coef[w0:, u0:]
        st0, st1 = c.strides
        view = np.lib.stride_tricks.as_strided(c, (4, 4, nr, nc), (st0, st1, s * st0, s * st1), writeable=False)
        return np.tensordot(kernels, view, axes=2)

    def fit(self, frame: np.ndarray, background: np.ndarray, col: float, row: float,
            a: float, b: float, angle: float, z: float | None = None) -> CentreFit | None:
        """Fit the centre starting at (col, row) px for a cell measured with semi-axes a >= b (m)
        at ``angle`` (rad from +x, object frame; the model takes the mean shape, module
        docstring) and depth z (None: in focus).  None when the
        cell's patch leaves the frame or the profile's grid, or the fit is degenerate."""
        r = self.r
        zf = r.scene.z_focus if z is None else z
        rho = r.objective.defocus_radius(zf - r.scene.z_focus)
        x, y = (float(v) for v in r.to_object(col, row))
        a, b, angle = self._mean_shape(a, b, angle)
        prof = self._profile_for(CellState(x, y, zf, a, b, angle), rho)
        H, W = frame.shape
        _, _, r0, r1, c0, c1 = r._patch(CellState(x, y, zf, a, b, angle))
        if r0 < 0 or c0 < 0 or r1 > H or c1 > W:
            return None
        bounds = (r0, r1, c0, c1)
        d = np.asarray(frame[r0:r1, c0:c1], float)
        B = np.asarray(background[r0:r1, c0:c1], float)
        sn = r.sensor
        if r.polarity > 0:
            w = r._illum[r0:r1, c0:c1]
        else:
            w = np.maximum(B - sn.offset, 0.0)
        g = sn.gain
        A, converged, it = math.nan, False, 0
        for it in range(1, self.max_iter + 1):
            maps = self._maps(prof, x, y, bounds)
            if maps is None:
                return None
            M0, Mx, My = w * maps[0], w * maps[1], w * maps[2]
            if math.isnan(A):           # first pass: the amplitude of the start, for the weights
                A = float(np.vdot(M0, d - B) / max(float(np.vdot(M0, M0)), 1e-300))
            mu = B + A * M0
            var = np.maximum(mu - sn.offset, 0.0) / g + (sn.read_noise / g) ** 2 + 1.0 / 12.0
            J = np.stack([M0.ravel(), Mx.ravel(), My.ravel()], axis=1)
            Jw = J / var.ravel()[:, None]
            try:
                sol = np.linalg.solve(J.T @ Jw, Jw.T @ (d - B).ravel())
            except np.linalg.LinAlgError:
                return None
            A = float(sol[0])
            if not abs(A) > 0:
                return None
            sx, sy = float(sol[1]) / A, float(sol[2]) / A
            x, y = x + sx, y + sy
            if math.hypot(sx, sy) > 2.0 * r.p:       # left the basin of the start: not trusted
                return None
            if math.hypot(sx, sy) < self.tol_px * r.p:
                converged = True
                break
        c, rw = r.to_pixel(x, y)
        return CentreFit(float(c), float(rw), A, it, converged)


def pixel_fisher_information(E: np.ndarray, gain: float, read_noise: float, offset: float,
                             bits: int | None) -> np.ndarray:
    """Fisher information about its expected photo-electrons E of one pixel's recorded value,
    per e-^2 (so that I_theta = sum I_E (dE/dtheta)^2).  The collected electrons
    N = Poisson(E) + Normal(0, sigma_read) are taken as Normal(E, E + sigma_read^2) (E >~ 10 e-
    here); with ``bits`` the value is the ADC's DN = clip(rint(N / g + offset), 0, 2^bits - 1)
    (Renderer.to_dn), a discrete variable with P_k = Phi(z_k+) - Phi(z_k-), z = (g (k -+ 1/2 -
    offset) - E) / s, and I_E = sum_k (dP_k / dE)^2 / P_k (the variance's dependence on E
    included); without it, N itself: I_E = 1 / v + 1 / (2 v^2), v = E + sigma_read^2."""
    from scipy.stats import norm

    E = np.asarray(E, float)
    v = E + read_noise ** 2
    if bits is None:
        return 1.0 / v + 0.5 / v ** 2
    s = np.sqrt(v)
    kmax = 2 ** bits - 1
    centre = E / gain + offset
    half = int(math.ceil(8.0 * float(s.max()) / gain)) + 1
    ks = np.arange(-half, half + 1)[:, None] + np.rint(centre).ravel()[None, :]
    ks = np.clip(ks, 0, kmax)
    Ef, sf = E.ravel()[None, :], s.ravel()[None, :]

    def z_and_slope(t):
        z = (t - Ef) / sf
        return z, -(1.0 + z / (2.0 * sf)) / sf

    lo_t = np.where(ks <= 0, -np.inf, gain * (ks - 0.5 - offset))
    hi_t = np.where(ks >= kmax, np.inf, gain * (ks + 0.5 - offset))
    zl, dl = z_and_slope(lo_t)
    zh, dh = z_and_slope(hi_t)
    P = norm.cdf(zh) - norm.cdf(zl)
    dP = (norm.pdf(np.where(np.isfinite(zh), zh, 0.0)) * np.where(np.isfinite(zh), dh, 0.0)
          - norm.pdf(np.where(np.isfinite(zl), zl, 0.0)) * np.where(np.isfinite(zl), dl, 0.0))
    # the clipped k rows repeat a value: count each (k, pixel) once
    first = np.ones_like(ks, bool)
    first[1:] = ks[1:] != ks[:-1]
    info = np.where(first & (P > 1e-300), dP ** 2 / np.maximum(P, 1e-300), 0.0).sum(axis=0)
    return info.reshape(E.shape)


def centre_cramer_rao(renderer: Renderer, cell: CellState, adc: bool = True) -> dict:
    """Cramer-Rao bound of the cell's centre (m) in one frame of ``renderer``: the inverse Fisher
    information of (x, y, amplitude) from the expected photo-electrons E(x, y) of the window's
    pixels (Renderer.expected: the cell at ``cell``, the background known), its derivatives by
    central differences (0.01 px), and the pixels' information about E
    (:func:`pixel_fisher_information`; ``adc`` False: shot and read noise only).  The amplitude
    (the cell's brightness or absorption) is a nuisance parameter.  Returns sigma_x, sigma_y (m)
    and their correlation."""
    r = renderer
    _, _, r0, r1, c0, c1 = r._patch(cell)
    win = (slice(max(r0 - 2, 0), r1 + 2), slice(max(c0 - 2, 0), c1 + 2))
    h = STEP_PX * r.p

    def E_at(dx=0.0, dy=0.0):
        return r.expected(CellState(cell.x + dx, cell.y + dy, cell.z, cell.a, cell.b, cell.angle,
                                    cell.vx, cell.vy), win)

    E0, Bg = E_at(), r.expected(None, win)
    dEx = (E_at(h) - E_at(-h)) / (2 * h)
    dEy = (E_at(0.0, h) - E_at(0.0, -h)) / (2 * h)
    dEA = E0 - Bg                        # d E / d ln(amplitude)
    sn = r.sensor
    I_E = pixel_fisher_information(E0, sn.gain, sn.read_noise, sn.offset, sn.bits if adc else None)
    J = np.stack([dEx.ravel(), dEy.ravel(), dEA.ravel()], axis=1)
    F = J.T @ (J * I_E.ravel()[:, None])
    C = np.linalg.inv(F)
    sx, sy = math.sqrt(C[0, 0]), math.sqrt(C[1, 1])
    return {"sigma_x": sx, "sigma_y": sy, "corr_xy": float(C[0, 1] / (sx * sy))}

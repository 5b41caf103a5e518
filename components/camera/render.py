"""Frame rendering: what the camera of the cell stretcher records, from the cell's true state.

Sources: thesis 2.2.3 (brightfield vs fluorescence), 4.4 (optics, sensor 512 x 480 with
24.8 um pixels, 0.62 um in the object plane at 40x), 5.2 (fluorescent fibroblasts too dim
for the high-speed camera at 1/20000 s), appendix C (AxioCam 20 ms exposure blur);
Janesick, *Photon Transfer* (2007) for the sensor noise model.

Image formation (object plane, SI, rows of a frame run along -y, columns along +x):

    C(r)   = cell "stain" map of the ellipse (x, y, a, b, angle) at the exposure midpoint:
             ``flat`` = anti-aliased indicator, ``sphere`` = projected thickness
             sqrt(1 - rho_e^2) of a volume-labelled ellipsoid (rho_e = elliptical radius);
    C'     = C * PSF(z - z_focus) * line(v t_exp)          (optics.blur; motion blur is the
             exact time integral of the position over the exposure for constant velocity);
    C_px   = pixel integral of C' (supersample s, block average: optics.bin_pixels);

    fluorescent:  E = t_exp p^2 [phi_bg I(r) W(r) + phi_cell (NA/0.6)^2 I(r) C_px]
    brightfield:  E = min(t_exp p^2 phi_bf, 0.6 full_well) I(r) W(r) (1 - k_cell C_px) (1 - debris)

with E the expected photo-electrons per pixel, p the object-plane pixel, I(r) the uneven
illumination (1 - v r^2/r_max^2 + g x/r_max), W(r) the channel-wall factor of the cross slot
(fluid where |x| < w/2 or |y| < w/2, walls in the four corners, edges blurred by the PSF)
and debris static Gaussian spots.  The fluorescence collected scales with NA^2
(collection solid angle).  The recorded frame is

    N = Poisson(E) + Normal(0, sigma_read),   DN = clip(round(N / g) + offset, 0, 2^bits - 1)

with g = full_well / (2^bits - 1) e-/DN.  The cell's shape is frozen during the exposure
(the exposure, <= 20 ms, is short against the cell's relaxation), only its position moves.
The photon rates are assumptions tuned so that the thesis's observations hold: 20 ms
fluorescence frames are good, 1/20000 s fluorescence frames are buried in read noise (5.2),
1/20000 s brightfield frames are fine (4.4.4, appendix C).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from components.camera import compiled_frame
from components.camera.optics import Objective, bin_pixels, blur


@dataclass(frozen=True)
class CellState:
    """True state of the cell at the exposure midpoint (m, rad, m/s)."""

    x: float
    y: float
    z: float = 0.0
    a: float = 5e-6
    b: float = 5e-6
    angle: float = 0.0
    vx: float = 0.0
    vy: float = 0.0


@dataclass
class SensorParams:
    width: int = 128                   # ROI columns (px)
    height: int = 128                  # ROI rows (px)
    full_well: float = 20000.0         # e- (assumed)
    read_noise: float = 20.0           # e- rms (assumed)
    bits: int = 8                      # Kodak SR: 8-bit (assumed)
    offset: float = 8.0                # DN dark offset (assumed)

    @property
    def gain(self) -> float:
        return self.full_well / (2 ** self.bits - 1)


@dataclass
class SceneParams:
    contrast: str = "fluorescent"       # or "brightfield"
    profile: str = "flat"               # "flat" or "sphere" (volume-labelled)
    phi_cell: float = 2.6e17            # e- / (s m^2), fluorescent cell at NA 0.6 (assumed)
    phi_bg: float = 2.6e16              # e- / (s m^2), fluorescent background (assumed)
    phi_bf: float = 1.0e21              # e- / (s m^2), brightfield lamp (assumed)
    k_cell: float = 0.4                 # brightfield absorption contrast of the cell
    channel_width: float = 100e-6       # cross-slot arm width (4.2)
    wall_factor_fl: float = 0.5         # wall / fluid background ratio, fluorescence
    wall_factor_bf: float = 0.35        # wall / fluid transmission ratio, brightfield
    vignetting: float = 0.15
    gradient: float = 0.05
    n_debris: int = 6
    debris_radius: float = 1.0e-6
    debris_contrast: float = 0.3
    z_focus: float = 0.0
    seed: int = 12345                   # fixes the debris layout


def ellipse_stain(X: np.ndarray, Y: np.ndarray, a: float, b: float, angle: float, h: float,
                  profile: str = "flat") -> np.ndarray:
    """Stain map of an ellipse centred at 0 on sample points X, Y (spacing h).

    ``flat``: coverage clip(1/2 - d/h, 0, 1) with d the first-order signed distance
    (F - 1)/|grad F|, F = elliptical radius; exact to O(h^2 / R) on a straight edge.
    ``sphere``: sqrt(1 - F^2) (projected thickness, peak 1).
    """
    c, s = math.cos(angle), math.sin(angle)
    u = c * X + s * Y
    v = -s * X + c * Y
    F = np.sqrt((u / a) ** 2 + (v / b) ** 2)
    if profile == "sphere":
        return np.sqrt(np.clip(1.0 - F ** 2, 0.0, None))
    u /= a ** 2                     # in place from here: the same operations, fewer temporaries
    v /= b ** 2
    np.square(u, out=u)
    np.square(v, out=v)
    u += v
    g = np.sqrt(u, out=u)
    g /= np.maximum(F, 1e-12)
    F -= 1.0
    d = np.divide(F, np.maximum(g, 1e-30, out=g), out=F)
    d /= h
    np.subtract(0.5, d, out=d)
    return np.clip(d, 0.0, 1.0, out=d)


@dataclass
class Renderer:
    """Renders ROI frames of a :class:`CellState` (see the module docstring)."""

    objective: Objective = field(default_factory=Objective)
    sensor: SensorParams = field(default_factory=SensorParams)
    scene: SceneParams = field(default_factory=SceneParams)
    exposure: float = 1e-3
    roi_centre: tuple[float, float] = (0.0, 0.0)
    supersample: int = 4
    cached_map: bool = False            # cell_map from a cached CellProfile (the camera's frames)
    map_tolerance: float = 3e-4         # px: largest boundary shift of a reused profile (CellProfile)

    def __post_init__(self):
        self._profile = None
        p = self.objective.pixel_size
        W, H = self.sensor.width, self.sensor.height
        self.p = p
        # object coordinates of pixel centres
        self.xc = self.roi_centre[0] + (np.arange(W) - (W - 1) / 2) * p
        self.yc = self.roi_centre[1] - (np.arange(H) - (H - 1) / 2) * p
        self._bg = self._background_expected()
        self._binned_background = None     # (b, draw_binned's sums of the cell-free frame)

    # ---- coordinates ------------------------------------------------------------------
    def to_pixel(self, x: float, y: float) -> tuple[float, float]:
        """Object (x, y) -> (col, row) in pixel units (pixel centres at integers)."""
        W, H = self.sensor.width, self.sensor.height
        return ((x - self.roi_centre[0]) / self.p + (W - 1) / 2,
                -(y - self.roi_centre[1]) / self.p + (H - 1) / 2)

    def to_object(self, col, row):
        W, H = self.sensor.width, self.sensor.height
        return (self.roi_centre[0] + (np.asarray(col) - (W - 1) / 2) * self.p,
                self.roi_centre[1] - (np.asarray(row) - (H - 1) / 2) * self.p)

    # ---- background ---------------------------------------------------------------------
    def _background_expected(self) -> np.ndarray:
        sc, ob = self.scene, self.objective
        X, Y = np.meshgrid(self.xc, self.yc)
        rmax = max(np.hypot(self.xc - self.roi_centre[0], 0).max(), 1e-12) * math.sqrt(2)
        R2 = ((X - self.roi_centre[0]) ** 2 + (Y - self.roi_centre[1]) ** 2) / rmax ** 2
        illum = 1.0 - sc.vignetting * R2 + sc.gradient * (X - self.roi_centre[0]) / rmax
        fluid = ((np.abs(X) < sc.channel_width / 2) | (np.abs(Y) < sc.channel_width / 2)).astype(float)
        fluid = ndimage.gaussian_filter(fluid, max(ob.psf_sigma / self.p, 0.3))
        rng = np.random.default_rng(sc.seed)
        debris = np.zeros_like(X)
        for _ in range(sc.n_debris):
            dx, dy = rng.uniform(self.xc.min(), self.xc.max()), rng.uniform(self.yc.min(), self.yc.max())
            r = sc.debris_radius * rng.uniform(0.5, 1.5)
            debris += sc.debris_contrast * np.exp(-((X - dx) ** 2 + (Y - dy) ** 2) / (2 * r ** 2))
        debris = np.clip(debris, 0, 0.9)
        area_t = self.p ** 2 * self.exposure
        if sc.contrast == "fluorescent":
            wall = sc.wall_factor_fl + (1 - sc.wall_factor_fl) * fluid
            self._illum = illum
            return area_t * sc.phi_bg * illum * wall * (1 + debris)  # debris autofluoresces
        if sc.contrast == "brightfield":
            wall = sc.wall_factor_bf + (1 - sc.wall_factor_bf) * fluid
            self._illum = illum * wall * (1 - debris)
            # the operator dims the lamp so the background stays below 60 % of full well
            return min(area_t * sc.phi_bf, 0.6 * self.sensor.full_well) * self._illum
        raise ValueError(f"contrast must be 'fluorescent' or 'brightfield': {sc.contrast!r}")

    # ---- the cell ---------------------------------------------------------------------------
    def _patch(self, cell: CellState):
        """(rho, L, r0, r1, c0, c1): defocus radius, motion and the pixel bounds of the patch
        that holds the blurred cell (its outline + 4 sigma_psf + rho + |L| / 2 + 3 px)."""
        ob, p = self.objective, self.p
        rho = ob.defocus_radius(cell.z - self.scene.z_focus)
        L = (cell.vx * self.exposure, cell.vy * self.exposure)
        half = max(cell.a, cell.b) + 4 * ob.psf_sigma + rho + 0.5 * math.hypot(*L) + 3 * p
        col, row = self.to_pixel(cell.x, cell.y)
        c0, c1 = int(math.floor(col - half / p)), int(math.ceil(col + half / p)) + 1
        r0, r1 = int(math.floor(row - half / p)), int(math.ceil(row + half / p)) + 1
        return rho, L, r0, r1, c0, c1

    def cell_map(self, cell: CellState) -> tuple[int, int, np.ndarray]:
        """Pixel-integrated, blurred stain map C_px on a patch: (row0, col0, patch); with
        ``cached_map`` interpolated from the cell's cached pixel-integrated profile
        (:class:`CellProfile`) when its shape is within ``map_tolerance`` of the cached one."""
        if self.cached_map:
            rho, L, r0, r1, c0, c1 = self._patch(cell)
            if math.hypot(*L) <= self.p:
                C = self._cell_profile(cell, rho).evaluate(self, cell, L, r0, r1, c0, c1)
                if C is not None:
                    return r0, c0, C
        return self.cell_map_direct(cell)

    def _cell_profile(self, cell: CellState, rho: float) -> "CellProfile":
        """The cached profile, rebuilt when ``cell``'s boundary lies more than ``map_tolerance``
        px from its shape's."""
        prof = self._profile
        if prof is None or prof.boundary_shift(cell, rho) > self.map_tolerance * self.p:
            prof = self._profile = CellProfile(self, cell, rho)
        return prof

    def cell_map_direct(self, cell: CellState) -> tuple[int, int, np.ndarray]:
        """C_px on the patch by the image formation of the module docstring: the stain on the
        s-times supersampled pixel grid, the FFT blur, the block average."""
        ob = self.objective
        rho, L, r0, r1, c0, c1 = self._patch(cell)
        # a blur wider than 3 px makes supersampling pointless: the stain is already smooth
        s = 1 if rho > 3 * self.p else self.supersample
        h = self.p / s
        # sub-sample centres in object coordinates relative to the cell centre
        xs = self.to_object(c0 - 0.5 + (np.arange((c1 - c0) * s) + 0.5) / s, 0)[0] - cell.x
        ys = self.to_object(0, r0 - 0.5 + (np.arange((r1 - r0) * s) + 0.5) / s)[1] - cell.y
        C = ellipse_stain(xs[None, :], ys[:, None], cell.a, cell.b, cell.angle, h, self.scene.profile)
        C = blur(C, h, ob.psf_sigma, rho, L)
        return r0, c0, bin_pixels(C, s)

    def light_misses(self, cell: CellState | None, region: tuple[slice, slice] | None = None) -> bool:
        """Whether the cell's light (its patch) misses the ROI or its ``region``: the expected
        frame is then the cell-free one."""
        if cell is None:
            return True
        H, W = self._bg.shape
        ra, rb, ca, cb = (0, H, 0, W) if region is None else (region[0].start, region[0].stop,
                                                              region[1].start, region[1].stop)
        _, _, r0, r1, c0, c1 = self._patch(cell)
        return r1 <= ra or c1 <= ca or r0 >= rb or c0 >= cb

    def expected(self, cell: CellState | None, region: tuple[slice, slice] | None = None) -> np.ndarray:
        """Expected photo-electrons per pixel of the ROI, or of its ``region`` (rows, columns)."""
        H, W = self._bg.shape
        ra, rb, ca, cb = (0, H, 0, W) if region is None else (region[0].start, region[0].stop,
                                                              region[1].start, region[1].stop)
        E = self._bg[ra:rb, ca:cb].copy()
        if cell is None:
            return E
        if self.light_misses(cell, region):
            return E
        r0, c0, C = self.cell_map(cell)
        rr0, cc0 = max(r0, ra), max(c0, ca)
        rr1, cc1 = min(r0 + C.shape[0], rb), min(c0 + C.shape[1], cb)
        if rr1 <= rr0 or cc1 <= cc0:
            return E
        Cv = C[rr0 - r0: rr1 - r0, cc0 - c0: cc1 - c0]
        sc, area_t = self.scene, self.p ** 2 * self.exposure
        if sc.contrast == "fluorescent":
            gain = area_t * sc.phi_cell * (self.objective.na / 0.6) ** 2
            E[rr0 - ra:rr1 - ra, cc0 - ca:cc1 - ca] += gain * self._illum[rr0:rr1, cc0:cc1] * Cv
        else:
            E[rr0 - ra:rr1 - ra, cc0 - ca:cc1 - ca] *= (1.0 - sc.k_cell * Cv)
        return E

    # ---- the sensor -----------------------------------------------------------------------------
    def digitise(self, E: np.ndarray, rng: np.random.Generator | None) -> np.ndarray:
        """Shot noise, read noise, full well and ADC: uint16 DN frame (no noise if rng is None)."""
        if rng is None:
            return self.to_dn(E.copy())
        N = rng.poisson(np.clip(E, 0, None)).astype(float) + rng.normal(0.0, self.sensor.read_noise, E.shape)
        return self.to_dn(N)

    def to_dn(self, N: np.ndarray) -> np.ndarray:
        """Full well and ADC of the collected electrons N (shot and read noise included)."""
        sn = self.sensor
        N = np.clip(N, 0, sn.full_well)
        DN = np.rint(N / sn.gain + sn.offset)
        return np.clip(DN, 0, 2 ** sn.bits - 1).astype(np.uint16)

    def draw_binned(self, E: np.ndarray | None, rng: np.random.Generator, b: int):
        """The electrons of a frame of expectation E summed over b x b bins, drawn without the
        pixels, and ``pixels()``, which gives the same frame's pixels (uint16 DN, as
        :meth:`digitise`).  Exact in distribution: a sum of independent Poisson counts is the
        Poisson count of the summed mean, and given it the counts are multinomial in proportion
        to E; the read noise of a bin is Normal(0, n sigma^2) over its n pixels, and given its
        sum S the pixels' are S/n + (w - mean w) with w iid Normal(0, sigma^2) (jointly iid
        Normal(0, sigma^2) again).  Bins at a side the ROI does not fill hold fewer pixels.  The
        bins' counts are numpy's: compiled_frame's table sampler was no faster on them (3840 bins
        of 130-370 e-, ~240 tables: 180 against 200 us warm, slower than numpy interleaved with
        other work, issue 14 s12c).
        ``E = None``: the cell-free frame (``expected(None)``), whose bin sums are made once.
        Returns (bin sums (rows, cols), pixels)."""
        if E is None:
            if self._binned_background is None or self._binned_background[0] != b:
                self._binned_background = (b, _binned(self._bg, b))
            Ep, lam, n = self._binned_background[1]
        else:
            Ep, lam, n = _binned(E, b)
        H, W = self._bg.shape if E is None else E.shape
        Hb, Wb = lam.shape
        counts = rng.poisson(lam)
        sigma = self.sensor.read_noise
        S = rng.normal(0.0, sigma * np.sqrt(n))

        def pixels() -> np.ndarray:
            inside = np.zeros(Ep.shape)
            inside[:H, :W] = 1.0
            blocks, inside = (a.reshape(Hb, b, Wb, b).swapaxes(1, 2).reshape(Hb * Wb, b * b) for a in (Ep, inside))
            lb, nb, cb = lam.ravel(), n.ravel(), counts.ravel()
            p = np.where(lb[:, None] > 0, blocks / np.where(lb > 0, lb, 1.0)[:, None], inside / nb[:, None])
            w = rng.normal(0.0, sigma, blocks.shape) * inside
            N = rng.multinomial(cb, p) + ((S.ravel() - w.sum(axis=1)) / nb)[:, None] * inside + w
            return self.to_dn(N.reshape(Hb, Wb, b, b).swapaxes(1, 2).reshape(Hb * b, Wb * b)[:H, :W])
        return counts + S, pixels

    def window_frame(self, cell: CellState | None, region: tuple[slice, slice], rng: np.random.Generator) -> np.ndarray:
        """The DN pixels of ``region`` of a frame of ``cell``: ``digitise(expected(cell, region), rng)``
        in distribution, made by one compiled call (components.camera.compiled_frame: the
        cached profile's spline at the pixel centres, exact Poisson shot noise by inversion from
        ``rng``'s bit generator, read noise from its normals, the ADC).  The cell's image comes
        from numpy (:meth:`expected`) where the profile does not serve (no ``cached_map``, motion
        over a pixel, a patch off the profile's grid); without a C compiler the whole frame is
        :meth:`digitise`'s."""
        lib = compiled_frame.library()
        if lib is None:
            return self.digitise(self.expected(cell, region), rng)
        H, W = self._bg.shape
        (ra, rb, _), (ca, cb, _) = region[0].indices(H), region[1].indices(W)
        sc = self.scene
        gain = self.p ** 2 * self.exposure * sc.phi_cell * (self.objective.na / 0.6) ** 2
        fluorescent = sc.contrast == "fluorescent"
        cell_patch = None
        if cell is not None:
            rho, L, r0, r1, c0, c1 = self._patch(cell)
            if not (r1 <= ra or c1 <= ca or r0 >= rb or c0 >= cb):       # light_misses(cell, region)
                if self.cached_map and math.hypot(*L) <= self.p:
                    prof = self._cell_profile(cell, rho)
                    m = int(math.ceil(math.hypot(*L) / prof.h)) if (L[0] or L[1]) else 0
                    cell_patch = (r0, r1, c0, c1, prof, float(self.xc[c0]), float(self.yc[r0]), cell.x, cell.y,
                                  L[0], L[1], m)
                    out = compiled_frame.window_frame(lib, rng, (ra, ca, rb - ra, cb - ca), self._bg, self._illum,
                                                      cell_patch, fluorescent, gain, sc.k_cell, self.sensor)
                    if out is not None:
                        return out[0]
                E = self.expected(cell, region)           # numpy's expected image, the compiled sensor
                return compiled_frame.window_frame(lib, rng, (0, 0) + E.shape, E, E, None, fluorescent, gain,
                                                   sc.k_cell, self.sensor)[0]
        return compiled_frame.window_frame(lib, rng, (ra, ca, rb - ra, cb - ca), self._bg, self._illum, None,
                                           fluorescent, gain, sc.k_cell, self.sensor)[0]

    def render(self, cell: CellState | None, rng: np.random.Generator | None = None) -> np.ndarray:
        return self.digitise(self.expected(cell), rng)

    def background_frame(self, rng: np.random.Generator | None, n_average: int = 16) -> np.ndarray:
        """The operator's background image (4.4.4 step 2): mean of n cell-free frames."""
        if rng is None:
            return self.digitise(self._bg, None).astype(float)
        return np.mean([self.digitise(self._bg, rng) for _ in range(n_average)], axis=0)

    @property
    def polarity(self) -> int:
        return 1 if self.scene.contrast == "fluorescent" else -1


def _bspline_weights(f: float) -> tuple[float, float, float, float]:
    """Cubic B-spline weights of the coefficients i - 1 .. i + 2 at i + f, 0 <= f < 1."""
    g = 1.0 - f
    f2, f3 = f * f, f * f * f
    return g * g * g / 6.0, (3.0 * f3 - 6.0 * f2 + 4.0) / 6.0, (-3.0 * f3 + 3.0 * f2 + 3.0 * f + 1.0) / 6.0, f3 / 6.0


_GAUSS2 = (0.5 - 0.5 / math.sqrt(3.0), 0.5 + 0.5 / math.sqrt(3.0))     # 2-point Gauss-Legendre on [0, 1]


class CellProfile:
    """The cell's pixel-integrated, blurred stain as a smooth function of the offset of a pixel
    centre from the cell centre, for one shape (a, b, angle) and defocus rho, without motion:

        P(u) = (1/s^2) sum_{m,n} (C * PSF)(u + d_mn),   d_mn the s x s sub-pixel offsets,

    the renderer's own C_px (Renderer.cell_map_direct) at a pixel whose centre lies u from the
    cell's.  It is computed once on the cell-centred grid u = k h (h = p / s, the same
    supersampling, stain and FFT blur) and held as cubic B-spline coefficients
    (scipy.ndimage.spline_filter); a frame evaluates the spline at its pixel centres (spacing s
    nodes, so one fractional offset per axis: 4 strided slices per axis) and averages the
    constant-velocity motion over the exposure by 2-point Gauss-Legendre quadrature on
    sub-segments of at most h.  The spline's error is that of the cubic interpolation of a
    function blurred by the PSF and the pixel box (tests/test_render_cache.py bounds it against
    the direct map).  A profile is reused while the boundary of the new shape lies within
    ``map_tolerance`` px of the cached one, delta = |da| + |db| + (a - b)|d angle| + |d rho|; the
    image is then that of a shape whose D differs by at most ~delta / R (3.7e-5 for a 5 um cell
    at the default 3e-4 px, against 1.0e-3 for the s.e. of a main-job level mean) and whose
    centre is exact.  The main job's held cell changes its shape by a median 7e-5 px (90 %:
    2.6e-4 px) per frame: at 1e-4 px the profile was rebuilt on 423 of its 781 frames, at 3e-4 px
    on 13 (scenarios/results/bench/i14_s10c/README.md)."""

    def __init__(self, r: "Renderer", cell: CellState, rho: float):
        ob, p = r.objective, r.p
        self.a, self.b, self.angle, self.rho = cell.a, cell.b, cell.angle, rho
        s = 1 if rho > 3 * p else 2 * r.supersample       # twice the direct map's: 2-4x closer to the
        h = p / s                                          # converged pixel integral than it (tested)
        # reach of the blurred cell + 1 px of motion + the spline's support, in nodes
        K = int(math.ceil((max(cell.a, cell.b) + 4 * ob.psf_sigma + rho + 7 * p) / h))
        t = (np.arange(2 * K + s) - K - (s - 1) / 2) * h     # the box means of s samples land on nodes
        C = ellipse_stain(t[None, :], -t[:, None], cell.a, cell.b, cell.angle, h, r.scene.profile)
        B = blur(C, h, ob.psf_sigma, rho)
        # the s x s box means P[i, j] = mean B[i:i + s, j:j + s] by two running-sum passes
        # (scipy's uniform_filter1d, its window [i, i + s - 1] at origin -(s // 2)): round-off of the
        # direct mean, ~100x cheaper than averaging a sliding-window view (issue 14, s11c)
        n = B.shape[0] - s + 1
        P = ndimage.uniform_filter1d(ndimage.uniform_filter1d(B, s, axis=0, origin=-(s // 2)), s, axis=1,
                                     origin=-(s // 2))[:n, :n]
        self.coef = ndimage.spline_filter(P, order=3, mode="mirror")
        self.s, self.h, self.K = s, h, K       # node k <-> offset (k - K) h (columns: +x, rows: -y)

    def boundary_shift(self, cell: CellState, rho: float) -> float:
        """Bound on the boundary displacement (m) between this profile's shape and ``cell``'s."""
        dphi = abs((cell.angle - self.angle + math.pi / 2) % math.pi - math.pi / 2)
        return (abs(cell.a - self.a) + abs(cell.b - self.b) + (cell.a - cell.b) * dphi
                + abs(rho - self.rho))

    def evaluate(self, r: "Renderer", cell: CellState, L, r0, r1, c0, c1) -> np.ndarray | None:
        """C_px on rows r0..r1-1, columns c0..c1-1 of the ROI, motion L = (Lx, Ly) over the
        exposure (None if the patch leaves the profile's grid): :meth:`kernel` applied to strided
        slices of the coefficients (pixel centres are s nodes apart)."""
        k = self.kernel(r, cell, L, r0, r1, c0, c1)
        if k is None:
            return None
        w0, u0, kernel = k
        s, nr, nc = self.s, r1 - r0, c1 - c0
        c = self.coef[w0:, u0:]
        st0, st1 = c.strides          # view [dw, du, i, j] = coef[w0 + dw + s i, u0 + du + s j]
        view = np.lib.stride_tricks.as_strided(c, (*kernel.shape, nr, nc), (st0, st1, s * st0, s * st1),
                                               writeable=False)
        return np.tensordot(kernel, view, axes=2)

    def kernel(self, r: "Renderer", cell: CellState, L, r0, r1, c0, c1):
        """(w0, u0, kernel): the quadrature points' spline weights summed into one small kernel
        over coefficient offsets, C_px at pixel (r0 + i, c0 + j) being sum_{dw, du} kernel[dw, du]
        coef[w0 + dw + s i, u0 + du + s j]; None if the patch rows r0..r1-1, columns c0..c1-1
        leave the profile's grid."""
        Lx, Ly = L
        m = int(math.ceil(math.hypot(Lx, Ly) / self.h)) if (Lx or Ly) else 0
        taus = (0.0,) if m == 0 else [(j + g) / m - 0.5 for j in range(m) for g in _GAUSS2]
        # node coordinates of the first pixel centre, rows (offset -y) and columns (offset +x)
        tw = [-(r.yc[r0] - (cell.y + tau * Ly)) / self.h + self.K for tau in taus]
        tu = [(r.xc[c0] - (cell.x + tau * Lx)) / self.h + self.K for tau in taus]
        iw, iu = [math.floor(t) for t in tw], [math.floor(t) for t in tu]
        w0, u0 = min(iw) - 1, min(iu) - 1
        kernel = np.zeros((max(iw) + 3 - w0, max(iu) + 3 - u0))
        for t_w, i_w, t_u, i_u in zip(tw, iw, tu, iu):
            kernel[i_w - 1 - w0:i_w + 3 - w0, i_u - 1 - u0:i_u + 3 - u0] += np.outer(
                _bspline_weights(t_w - i_w), _bspline_weights(t_u - i_u))
        kernel /= len(taus)
        s, nr, nc = self.s, r1 - r0, c1 - c0
        N0, N1 = self.coef.shape
        if w0 < 0 or u0 < 0 or w0 + kernel.shape[0] + s * (nr - 1) > N0 or u0 + kernel.shape[1] + s * (nc - 1) > N1:
            return None
        return w0, u0, kernel


def _binned(E: np.ndarray, b: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Ep, lam, n) of Renderer.draw_binned: E clipped at 0 and zero-padded to whole b x b bins,
    its bin sums and the ROI pixels per bin (read-only: the background's are cached)."""
    H, W = E.shape
    Hb, Wb = -(-H // b), -(-W // b)
    Ep = np.zeros((Hb * b, Wb * b))
    Ep[:H, :W] = np.clip(E, 0, None)
    lam = Ep.reshape(Hb, b, Wb, b).sum(axis=(1, 3))
    n = np.full((Hb, Wb), float(b * b))
    n[-1] = b * (H - (Hb - 1) * b)
    n[:, -1] *= (W - (Wb - 1) * b) / b
    for a in (Ep, lam, n):
        a.flags.writeable = False
    return Ep, lam, n

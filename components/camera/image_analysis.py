"""Image analysis of a cell-stretcher frame: find the cell, fit an ellipse, report D.

Sources: thesis 4.4.4 and appendix K (the Matlab program: background subtraction, contrast
enhancement, im2bw, imfill, bwboundaries, ellipse fit); Halir & Flusser, "Numerically
stable direct least squares fitting of ellipses", WSCG 1998; Fitzgibbon, Pilu & Fisher,
IEEE PAMI 21 (1999); Otsu, IEEE SMC 9 (1979).

Pipeline (:func:`analyse`), vectorised numpy / scipy.ndimage / scikit-image; steps 2-6 and the
fit of the contour method also in C (components.camera.compiled_analysis: one call per window,
the same measurement to round-off, this Python path where no C compiler works):

1. background subtraction, polarity: g = s (I - B), s = +1 fluorescent, -1 brightfield;
2. noise estimate sigma_n^2 = <(g[i, j+1] - g[i, j])^2> / 2 (neighbour differences: blind
   to the smooth background, includes the quantisation noise 1/12 DN^2);
3. denoising and anti-aliasing: Gaussian filter of sigma_d px (default 2); white noise drops to
   sigma_n / (2 sqrt(pi) sigma_d).  The filter is also what makes the contour independent of
   where the outline falls on the pixel grid: the sampled image of a sharp cell edge (PSF
   sigma ~0.3 px at 40x / 0.6) carries aliased spatial frequencies near the sampling
   frequency 1/p, which move the half-level contour with the sub-pixel phase (period 1 px);
   the filter attenuates what folds to near the Nyquist frequency 1/(2p) by
   exp(-pi^2 sigma_d^2 / 2) (7e-3 at sigma_d = 1, 3e-9 at 2); what folds to low frequencies
   no filter removes, and sets the floor (the intensity moments' 3.8e-5, below).
   Measured, noise-free, D = 0.022 along x, 200 random sub-pixel positions, brightfield 40x /
   60 fps: the spread of D is 4.1e-4 at sigma_d = 1 (the old default), 8.1e-5 at 2, 6.1e-5 at
   2.5, against a per-frame sigma of 8.5e-4 / 9.4e-4 / 1.0e-3 (scenarios/results/classify.md
   section 4); the wider blur's larger curvature shift is removed to first order (step 7), its
   second-order residue is a gain error of -1 % (calibrated, components.camera.noise_model);
4. automatic threshold: Otsu's, floored at median + k sigma (k = ``min_snr``) so that a
   cell-free frame is "not found" instead of segmenting noise (k = 10: with the 2 px filter a
   dim fluorescent frame's rounded noise, 0.1 DN of shot noise per pixel, is not white and
   exceeded 6 sigma in 12 of 40 cell-free 256 x 240 frames, 1 at 8, 0 at 10; a 60 fps
   fluorescent cell reads snr ~55);
5. connected components (8-connectivity), the largest or the one nearest to a guess;
   hole filling; an object touching the ROI border is rejected ("edge");
6. boundary.  ``method="contour"`` (default): the sub-pixel iso-contour (marching
   squares) of the denoised image at the level B0 + l (P - B0), with B0 the background
   median, P the object's 95th percentile (plateau) and l = ``edge_level`` (1/2: for a
   straight edge and a symmetric PSF the half-level crossing is the true edge).
   ``method="pixel"``: the thesis's route, the centres of the boundary pixels of the
   binary object (bwboundaries), which quantises the boundary to the pixel grid.
   ``method="moments"``: no boundary; the shape from the second central moments of the
   background-subtracted intensity g over the object dilated by ``moment_margin`` px,
   M = sum g (r - r_c)(r - r_c)' / sum g, less the isotropic variance the optics and the
   pixel box add, s^2 = sigma_psf^2 + 1/12 px^2 (a Gaussian PSF convolved with the stain adds
   its variance to the moments exactly; pixel integration adds 1/12).  For a uniform
   ellipse M = diag(a^2, b^2)/4 in its own frame, so a = 2 sqrt(lambda_1), b = 2 sqrt(lambda_2)
   (a projected-thickness profile has a^2/5: the sizes scale, a/b and D do not).  Moments
   of a sampled image depend on the sub-pixel position only through its aliased frequencies
   (3.8e-5 spread in D, same set-up as step 3), but every pixel's noise enters weighted by
   r^2: 1.5e-3 per frame at margin 2 (1.6x the 2 px contour's), so the contour is the default;
7. curvature correction (contour method): a Gaussian blur of total variance
   s^2 = sigma_d^2 + sigma_psf^2 + 1/12 (denoising, optics, pixel box, in px^2) moves the
   half-level contour inwards by s^2 kappa / 2, kappa the local curvature, so
   a = a_m + s^2 a_m / (2 b_m^2),  b = b_m + s^2 b_m / (2 a_m^2)  (first order; the
   optics' sigma is passed by the camera as ``psf_sigma_px``);
8. the Halir-Flusser fit (below); centre, semi-axes a >= b, angle, quality = rms Sampson
   distance of the boundary points to the conic (px);
9. deformation.  The primary output is the thesis's signed Taylor deformation along the
   flow axes (section 3.5: X along the outflow, Y along the inflow),

       D_x = (X - Y) / (X + Y),  X = sqrt(a^2 cos^2 phi + b^2 sin^2 phi),
                                 Y = sqrt(a^2 sin^2 phi + b^2 cos^2 phi),

   X, Y the half-extents of the fitted ellipse along the frame's columns (the outlet axis x)
   and rows (the inlet axis y), phi its angle; D_x = D cos 2 phi + O(D^3).  D_x is linear in
   the boundary noise at small D, so its mean is the true D_x (unbiased, tests/
   test_image_analysis.py).  The unsigned D = (a - b)/(a + b) and phi are secondary outputs:
   at D ~ 0 the unsigned D is the length of the 2-D noise vector (D cos 2phi, D sin 2phi)
   and follows a Rayleigh law, mean sqrt(pi/2) sigma_D = 1.25 sigma_D however many frames
   are averaged.

Halir & Flusser (1998).  The conic A x^2 + B xy + C y^2 + D x + E y + F = 0 with the
ellipse constraint 4AC - B^2 = 1 minimises ||D a||^2 (Fitzgibbon).  Split the design matrix
into quadratic D1 = [x^2, xy, y^2] and linear D2 = [x, y, 1] parts, a = [a1; a2]:

    S1 = D1'D1, S2 = D1'D2, S3 = D2'D2,   T = -S3^-1 S2',   a2 = T a1,
    M = C1^-1 (S1 + S2 T),   C1^-1 = [[0, 0, 1/2], [0, -1, 0], [1/2, 0, 0]],
    M a1 = lambda a1,  a1 = the eigenvector with 4 a1[0] a1[2] - a1[1]^2 > 0.

The points are first centred and scaled (x - mean) / s, s the rms radius / sqrt 2, and the
conic is mapped back analytically: this is what makes the fit stable for boundary
coordinates of a few hundred px (Halir & Flusser's own recommendation).

Coordinates returned by :func:`analyse` are pixel coordinates (col, row), pixel centres at
integers, angle measured from +col towards +row; the camera converts to object SI.
Error model of the fitted D (derived in tests/test_image_analysis.py and the accuracy
study): for N independent boundary samples with radial error sigma_r on a circle of
radius R the cos 2theta amplitude c2 of r(theta) = R (1 + D cos 2theta) has standard error
sigma_r sqrt(2/N), so sigma_D = sigma_r sqrt(2/N) / R; the pixel method has
sigma_r = p / sqrt 12.
"""
from __future__ import annotations

import math
from functools import lru_cache
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage
from skimage.measure import find_contours

from components.camera import compiled_analysis
from components.cell.reduced import axis_deformation

STATUS_OK = "ok"


class EllipseFitError(ValueError):
    pass


def fit_conic_halir_flusser(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Halir-Flusser direct least-squares ellipse: conic [A, B, C, D, E, F], unit norm, A > 0."""
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.size != y.size or x.size < 5:
        raise EllipseFitError("need at least 5 points of equal count")
    n = x.size
    mx, my = float(x.sum()) / n, float(y.sum()) / n
    xn, yn = x - mx, y - my
    s = math.sqrt(0.5 * float(xn @ xn + yn @ yn) / n)
    if not s > 0:
        raise EllipseFitError("degenerate point set")
    xn /= s
    yn /= s
    Dm = np.empty((6, x.size))              # rows [x^2, xy, y^2 | x, y, 1]: one product gives S1, S2, S3
    np.multiply(xn, xn, out=Dm[0])
    np.multiply(xn, yn, out=Dm[1])
    np.multiply(yn, yn, out=Dm[2])
    Dm[3], Dm[4], Dm[5] = xn, yn, 1.0
    S = Dm @ Dm.T
    S1, S2, S3 = S[:3, :3], S[:3, 3:], S[3:, 3:]
    try:
        T = -np.linalg.solve(S3, S2.T)
    except np.linalg.LinAlgError as exc:
        raise EllipseFitError("singular linear scatter matrix (collinear points)") from exc
    M = S1 + S2 @ T
    M = M[[2, 1, 0]] * _C1_INV_DIAG          # C1^-1 M: rows [M2 / 2, -M1, M0 / 2]
    w, V = np.linalg.eig(M)
    V = np.real(V)
    cond = 4.0 * V[0] * V[2] - V[1] ** 2
    ok = np.flatnonzero(cond > 0)
    if ok.size == 0:
        raise EllipseFitError("no elliptical solution")
    # with noise-free data several eigenvalues can be ~0; the ellipse one has cond > 0
    k = ok[np.argmin(np.abs(np.real(w[ok])))]
    a1 = V[:, k]
    A, B, C = a1
    Dn, En, Fn = T @ a1
    # back to the original coordinates: multiply the normalised conic by s^2
    P = np.array([
        A, B, C,
        -2 * A * mx - B * my + Dn * s,
        -B * mx - 2 * C * my + En * s,
        A * mx ** 2 + B * mx * my + C * my ** 2 - Dn * s * mx - En * s * my + Fn * s ** 2,
    ])
    P /= math.sqrt(float(P @ P))
    return P if P[0] >= 0 else -P


_C1_INV_DIAG = np.array([[0.5], [-1.0], [0.5]])


def conic_to_ellipse(P: np.ndarray) -> tuple[float, float, float, float, float]:
    """Conic -> (xc, yc, a, b, angle): semi-axes a >= b, angle of a in (-pi/2, pi/2]."""
    A, B, C, D, E, F = (float(v) for v in P)
    det = A * C - B * B / 4
    if not det > 0:
        raise EllipseFitError("conic is not an ellipse")
    # centre: 2 Q (xc, yc) = -(D, E), Q = [[A, B/2], [B/2, C]] (Cramer's rule)
    xc = (-D * C + E * B / 2) / (2 * det)
    yc = (-E * A + D * B / 2) / (2 * det)
    F0 = F + 0.5 * (D * xc + E * yc)
    # eigenvalues of Q, ascending: lam0 <-> the major axis, at angle (1/2) atan2(B, A - C) + pi/2
    mean, half = 0.5 * (A + C), math.hypot(0.5 * (A - C), 0.5 * B)
    lam = (mean - half, mean + half)
    if not (-F0 / lam[0] > 0 and -F0 / lam[1] > 0):
        raise EllipseFitError("imaginary ellipse")
    a, b = math.sqrt(-F0 / lam[0]), math.sqrt(-F0 / lam[1])
    ang = 0.5 * math.atan2(B, A - C) + math.pi / 2
    ang = (ang + math.pi / 2) % math.pi - math.pi / 2
    if ang <= -math.pi / 2 + 1e-15:
        ang += math.pi
    return float(xc), float(yc), a, b, ang


def ellipse_conic(xc, yc, a, b, angle) -> np.ndarray:
    """Unit-norm conic of an ellipse (for tests and overlays)."""
    c, s = math.cos(angle), math.sin(angle)
    A = c * c / a ** 2 + s * s / b ** 2
    B = 2 * c * s * (1 / a ** 2 - 1 / b ** 2)
    C = s * s / a ** 2 + c * c / b ** 2
    D = -2 * A * xc - B * yc
    E = -B * xc - 2 * C * yc
    F = A * xc ** 2 + B * xc * yc + C * yc ** 2 - 1
    P = np.array([A, B, C, D, E, F])
    P /= np.linalg.norm(P)
    return P if P[0] >= 0 else -P


def sampson_rms(P: np.ndarray, x: np.ndarray, y: np.ndarray) -> float:
    """rms first-order geometric distance |Q(x)| / |grad Q(x)| of points to a conic."""
    A, B, C, D, E, F = P
    q = A * x * x + B * x * y + C * y * y + D * x + E * y + F
    gx, gy = 2 * A * x + B * y + D, B * x + 2 * C * y + E
    return float(np.sqrt(np.mean(q * q / np.maximum(gx * gx + gy * gy, 1e-300))))


def fit_ellipse(x, y):
    """Convenience: (xc, yc, a, b, angle, conic, rms residual)."""
    P = fit_conic_halir_flusser(x, y)
    return (*conic_to_ellipse(P), P, sampson_rms(P, np.asarray(x, float), np.asarray(y, float)))


@dataclass
class Measurement:
    """Result of :func:`analyse`, pixel units (see the module docstring)."""

    found: bool
    status: str
    x: float = math.nan            # ellipse centre, col
    y: float = math.nan            # ellipse centre, row
    a: float = math.nan            # semi-major (px)
    b: float = math.nan            # semi-minor (px)
    angle: float = math.nan        # rad, from +col towards +row
    D: float = math.nan            # unsigned (a - b)/(a + b)
    D_x: float = math.nan          # signed (X - Y)/(X + Y) along cols (outflow) / rows (inflow)
    quality: float = math.nan      # rms Sampson residual (px)
    area: float = 0.0              # object pixels
    snr: float = 0.0               # object plateau / denoised noise
    level: float = math.nan        # edge level used
    boundary: np.ndarray | None = field(default=None, repr=False)   # (n, 2) as (col, row)


def _not_found(status, **kw) -> Measurement:
    return Measurement(False, status, **kw)


_STRUCT8 = np.ones((3, 3), bool)
_STRUCT4 = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], bool)


def _otsu(v: np.ndarray, nbins: int = 256) -> float:
    """Otsu's threshold of the values v: skimage's ``threshold_otsu`` (256 bins over
    [min, max], threshold = the centre of the last bin of the lower class) computed with
    ``np.bincount`` instead of ``np.histogram`` (several times cheaper on small arrays)."""
    v = v.ravel()
    lo, hi = float(v.min()), float(v.max())
    if not hi > lo:
        raise ValueError("constant image")
    idx = ((v - lo) * (nbins / (hi - lo))).astype(np.intp)
    np.minimum(idx, nbins - 1, out=idx)
    hist = np.bincount(idx, minlength=nbins).astype(float)
    centres = lo + (np.arange(nbins) + 0.5) * ((hi - lo) / nbins)
    w1 = np.cumsum(hist)
    w2 = np.cumsum(hist[::-1])[::-1]
    m1 = np.cumsum(hist * centres) / np.maximum(w1, 1e-300)
    m2 = (np.cumsum((hist * centres)[::-1]) / np.maximum(w2[::-1], 1e-300))[::-1]
    var = w1[:-1] * w2[1:] * (m1[:-1] - m2[1:]) ** 2
    return float(centres[int(np.argmax(var))])


@lru_cache(maxsize=8)
def _gaussian_weights(sigma: float, truncate: float) -> np.ndarray:
    """The normalised 1-D Gaussian of scipy.ndimage.gaussian_filter (radius int(truncate sigma
    + 1/2)), made once: the separable filter is then two correlate1d passes (mode reflect)."""
    x = np.arange(-int(truncate * sigma + 0.5), int(truncate * sigma + 0.5) + 1, dtype=float)
    w = np.exp((-0.5 / (sigma * sigma) * x) * x)
    w /= w.sum()
    w.flags.writeable = False
    return w


def _fill_holes(obj: np.ndarray) -> np.ndarray:
    """ndimage.binary_fill_holes(obj) (4-connected holes) by one labelling of the complement:
    its components that touch the array's border are outside, the others are holes."""
    lab, n = ndimage.label(~obj, structure=_STRUCT4)
    if n == 0:
        return obj.copy()
    outside = np.zeros(n + 1, bool)
    for edge in (lab[0], lab[-1], lab[:, 0], lab[:, -1]):
        outside[edge] = True
    outside[0] = False                  # the object itself
    return ~outside[lab]


def _percentile(v: np.ndarray, q: float) -> float:
    """np.percentile(v, q) (linear interpolation) by a partial sort of the two neighbours."""
    n = v.size
    k = q / 100.0 * (n - 1)
    i = int(math.floor(k))
    if i >= n - 1:
        return float(v.max())
    part = np.partition(v, (i, i + 1))
    return float(part[i] + (k - i) * (part[i + 1] - part[i]))


def analyse(frame: np.ndarray, background: np.ndarray | None = None, polarity: int = 1,
            sigma_denoise: float = 2.0, edge_level: float = 0.5, method: str = "contour",
            min_snr: float = 10.0, min_area: int = 12, select: str = "largest",
            guess: tuple[float, float] | None = None, max_residual: float = 0.5,
            keep_boundary: bool = False, psf_sigma_px: float = 0.0,
            correct_curvature: bool = True, hint: tuple[float, float] | None = None,
            search_window: int = 32, moment_margin: int = 2, complete=None, compiled: bool = True) -> Measurement:
    """Measure the cell in one frame (see the module docstring); never raises on content.

    ``hint`` = (col, row), e.g. the last measured or the predicted centre: the whole pipeline
    (statistics, denoising, threshold, labels, contour) then runs on the window of
    half-width ``search_window`` px around it, and the results are mapped back to frame
    coordinates.  If the window finds no cell, or the object / contour touches a window side
    that is not a frame side, the full frame is analysed instead (fallback), so a wrong hint
    costs time but never a measurement.  The window's background median and noise come from
    the window's pixels, so the level differs slightly from the full frame's (far below the
    stated accuracy, tests/test_image_analysis.py).  ``complete`` (optional) is called before
    the full frame is analysed: a caller that made only the window's pixels (``analysis_window``)
    makes the rest there.  ``compiled`` (default): the contour method's steps 2-6 and fit by the
    compiled window analysis when a C compiler is available (compiled_analysis), else here.
    """
    frame = np.asarray(frame)
    if frame.ndim != 2 or min(frame.shape) < 8:
        return _not_found("bad_frame")
    H, W = frame.shape
    win = analysis_window(frame.shape, hint, search_window)
    if win is not None:
        (r0, r1), (c0, c1) = (win[0].start, win[0].stop), (win[1].start, win[1].stop)
        m = _analyse(frame[win], None if background is None else np.asarray(background)[win],
                     polarity, sigma_denoise, edge_level, method, min_snr, min_area, select,
                     None if guess is None else (guess[0] - c0, guess[1] - r0), max_residual,
                     keep_boundary, psf_sigma_px, correct_curvature,
                     (r0 > 0, c0 > 0, r1 < H, c1 < W), moment_margin, compiled)
        if m.found:
            m.x += c0
            m.y += r0
            if m.boundary is not None:
                m.boundary += (c0, r0)
            return m
    if complete is not None:
        complete()
    return _analyse(frame, background, polarity, sigma_denoise, edge_level, method, min_snr,
                    min_area, select, guess, max_residual, keep_boundary, psf_sigma_px,
                    correct_curvature, (False, False, False, False), moment_margin, compiled)


def analysis_window(shape, hint, search_window: int = 32) -> tuple[slice, slice] | None:
    """The window of half-width ``search_window`` px around ``hint`` = (col, row) that
    ``analyse`` searches first, or None when it analyses the full frame straight away."""
    if hint is None or not all(math.isfinite(float(h)) for h in hint):
        return None
    H, W = shape
    hw = max(int(search_window), 8)
    c, r = int(round(float(hint[0]))), int(round(float(hint[1])))
    r0, r1 = max(r - hw, 0), min(r + hw + 1, H)
    c0, c1 = max(c - hw, 0), min(c + hw + 1, W)
    if r1 - r0 >= 16 and c1 - c0 >= 16 and (r1 - r0 < H or c1 - c0 < W):
        return slice(r0, r1), slice(c0, c1)
    return None


def _analyse(frame, background, polarity, sigma_denoise, edge_level, method, min_snr, min_area,
             select, guess, max_residual, keep_boundary, psf_sigma_px, correct_curvature,
             inner_sides, moment_margin=2, compiled=True) -> Measurement:
    """The pipeline on one array.  ``inner_sides`` = (top, left, bottom, right): True where the
    array side is a window cut inside the frame (touching it means "look at the full frame").
    ``compiled``: steps 2-6 of the contour method by the C library (compiled_analysis) when it
    is available, else (and for the other methods) in numpy / scipy / scikit-image."""
    if background is not None:
        g = np.subtract(frame, background, dtype=float)
    else:
        g = np.array(frame, dtype=float)
    if polarity < 0:
        np.negative(g, out=g)
    if g.ndim != 2 or min(g.shape) < 8:
        return _not_found("bad_frame")
    fn = compiled_analysis.library() if compiled and method == "contour" and select == "largest" \
        and sigma_denoise > 0 else None
    if fn is not None:
        code, out, pts, conic = compiled_analysis.window_stages(
            fn, g, _gaussian_weights(float(sigma_denoise), 3.0), float(sigma_denoise), min_snr, min_area, edge_level)
        if code == compiled_analysis.FIT:
            return _boundary_measurement(pts[:, 0], pts[:, 1], g.shape[0], g.shape[1], float(out[3]), float(out[2]),
                                         float(out[4]), method, sigma_denoise, psf_sigma_px, correct_curvature,
                                         max_residual, keep_boundary, conic)
        if code != compiled_analysis.TIE:
            return _not_found(compiled_analysis.STATUS[code], area=float(out[3]), snr=float(out[2]))
    med = _percentile(g[::2, ::2].ravel(), 50.0)      # the median
    # pixel noise from neighbour differences (robust to smooth structure, sees quantisation)
    dg = np.diff(g[::2], axis=1)
    sigma_n = math.sqrt(0.5 * float(np.vdot(dg, dg)) / dg.size)
    if sigma_denoise > 0:
        w = _gaussian_weights(float(sigma_denoise), 3.0)
        den = ndimage.correlate1d(ndimage.correlate1d(g, w, axis=0), w, axis=1)
        sigma_d = sigma_n / (2 * math.sqrt(math.pi) * sigma_denoise)
    else:
        den, sigma_d = g, sigma_n
    sigma_d = max(sigma_d, 1e-3)       # quantised noise-free frames
    floor = med + min_snr * sigma_d
    dmax = float(den.max())
    if not dmax > floor:
        return _not_found("no_object", snr=float((dmax - med) / sigma_d))
    try:
        t = max(_otsu(den[::2, ::2]), floor)   # Otsu on a 2x subsample: same level, 4x cheaper
    except ValueError:
        return _not_found("no_object")
    labels, n = ndimage.label(den > t, structure=_STRUCT8)
    if n == 0:
        return _not_found("no_object")
    areas = np.bincount(labels.ravel())[1:]
    if select == "nearest" and guess is not None:
        com = np.array(ndimage.center_of_mass(np.ones_like(den), labels, np.arange(1, n + 1)))
        d2 = (com[:, 1] - guess[0]) ** 2 + (com[:, 0] - guess[1]) ** 2
        d2[areas < min_area] = np.inf
        k = int(np.argmin(d2)) + 1
    else:
        k = int(np.argmax(areas)) + 1
    if areas[k - 1] < min_area:
        return _not_found("too_small", area=float(areas[k - 1]))
    sl = ndimage.find_objects(labels, max_label=k)[k - 1]
    H, W = g.shape
    if sl[0].start == 0 or sl[1].start == 0 or sl[0].stop == H or sl[1].stop == W:
        return _not_found("edge", area=float(areas[k - 1]))
    obj = _fill_holes(labels[sl] == k)
    vals = den[sl][obj]
    top = _percentile(vals, 95)
    snr = (top - med) / sigma_d
    level = med + edge_level * (top - med)
    # crop with a margin for the contour / boundary
    r0, r1 = max(sl[0].start - 3, 0), min(sl[0].stop + 3, H)
    c0, c1 = max(sl[1].start - 3, 0), min(sl[1].stop + 3, W)
    crop = den[r0:r1, c0:c1]
    if method == "contour":
        contours = find_contours(crop, level)
        if not contours:
            return _not_found("fit_failed", area=float(vals.size), snr=snr)
        cnt = max(contours, key=len)
        if len(cnt) > 1 and cnt[0, 0] == cnt[-1, 0] and cnt[0, 1] == cnt[-1, 1]:
            cnt = cnt[:-1]
        rows, cols = cnt[:, 0] + r0, cnt[:, 1] + c0
        if rows.min() <= 0 or cols.min() <= 0 or rows.max() >= H - 1 or cols.max() >= W - 1:
            return _not_found("edge", area=float(vals.size), snr=snr)
    elif method == "pixel":
        mask = ndimage.binary_fill_holes(crop > level)
        lab, m = ndimage.label(mask, structure=_STRUCT8)
        if m == 0:
            return _not_found("fit_failed", snr=snr)
        mask = lab == (int(np.argmax(np.bincount(lab.ravel())[1:])) + 1)
        inner = ndimage.binary_erosion(mask, structure=_STRUCT4)
        rr, cc = np.nonzero(mask & ~inner)
        rows, cols = rr + r0, cc + c0
        if any(inner_sides) and (rr.min() + r0 <= 0 or cc.min() + c0 <= 0
                                 or rr.max() + r0 >= H - 1 or cc.max() + c0 >= W - 1):
            return _not_found("edge", area=float(vals.size), snr=snr)
    elif method == "moments":
        return _moments(g, obj, sl, H, W, float(vals.size), snr, level, psf_sigma_px, moment_margin)
    else:
        raise ValueError(f"method must be 'contour', 'pixel' or 'moments': {method!r}")
    return _boundary_measurement(cols, rows, H, W, float(vals.size), snr, level, method, sigma_denoise,
                                 psf_sigma_px, correct_curvature, max_residual, keep_boundary)


def _boundary_measurement(cols, rows, H, W, area, snr, level, method, sigma_denoise, psf_sigma_px,
                          correct_curvature, max_residual, keep_boundary, conic=None) -> Measurement:
    """Steps 7-9 on the boundary points (cols, rows) of the object of ``area`` pixels in an
    H x W array: the ellipse fit (``conic`` = (P, rms Sampson distance) when the compiled
    window stages fitted it), the curvature correction (contour method) and D."""
    try:
        if conic is None:
            xc, yc, a, b, ang, _, res = fit_ellipse(cols, rows)
        else:
            P, res = conic
            xc, yc, a, b, ang = conic_to_ellipse(P)
    except (EllipseFitError, np.linalg.LinAlgError):
        return _not_found("fit_failed", area=area, snr=snr)
    if not (math.isfinite(a) and math.isfinite(b)) or b <= 0 or not (0 <= xc < W and 0 <= yc < H):
        return _not_found("fit_failed", area=area, snr=snr)
    if method == "contour" and correct_curvature:
        # the half-level contour of an edge blurred by a Gaussian s lies s^2 kappa / 2 inside
        # the true edge (kappa = curvature: a / b^2 at the major vertices, b / a^2 at the minor)
        s2 = sigma_denoise ** 2 + psf_sigma_px ** 2 + 1.0 / 12.0
        a, b = a + s2 * a / (2 * b * b), b + s2 * b / (2 * a * a)
    if b < 1.0 or (a - b) / (a + b) > 0.6:
        # not a cell: with the 2 px filter a dim fluorescent frame's noise forms blobs of
        # 20-40 px (above min_area) whose contours fit needle-like "ellipses" (b 0.1-0.6 px)
        return _not_found("fit_failed", area=area, snr=snr)
    status = STATUS_OK if res <= max(max_residual, 0.05 * b) else "poor_fit"
    return Measurement(status == STATUS_OK, status, xc, yc, a, b, ang, (a - b) / (a + b),
                       axis_deformation(a, b, ang), res, area, float(snr), level,
                       np.column_stack([cols, rows]) if keep_boundary else None)


def _moments(g, obj, sl, H, W, area, snr, level, psf_sigma_px, margin) -> Measurement:
    """Shape from the background-subtracted intensity moments inside the object dilated by
    ``margin`` px (module docstring, method ``moments``)."""
    r0, r1 = sl[0].start - margin, sl[0].stop + margin
    c0, c1 = sl[1].start - margin, sl[1].stop + margin
    if r0 < 0 or c0 < 0 or r1 > H or c1 > W:
        return _not_found("edge", area=area, snr=snr)
    mask = np.zeros((r1 - r0, c1 - c0), bool)
    mask[margin:-margin, margin:-margin] = obj
    mask = ndimage.binary_dilation(mask, structure=_STRUCT8, iterations=margin)
    rr, cc = np.nonzero(mask)
    w = g[r0:r1, c0:c1][mask]
    S = float(w.sum())
    if not S > 0:
        return _not_found("fit_failed", area=area, snr=snr)
    xc, yc = float(w @ cc) / S, float(w @ rr) / S
    dx, dy = cc - xc, rr - yc
    s2 = psf_sigma_px ** 2 + 1.0 / 12.0
    mxx, myy, mxy = float(w @ (dx * dx)) / S - s2, float(w @ (dy * dy)) / S - s2, float(w @ (dx * dy)) / S
    half = 0.5 * (mxx + myy)
    q = math.hypot(0.5 * (mxx - myy), mxy)
    if not half - q > 0:
        return _not_found("fit_failed", area=area, snr=snr)
    a, b = 2.0 * math.sqrt(half + q), 2.0 * math.sqrt(half - q)
    ang = 0.5 * math.atan2(2 * mxy, mxx - myy)
    return Measurement(True, STATUS_OK, xc + c0, yc + r0, a, b, ang, (a - b) / (a + b),
                       axis_deformation(a, b, ang), math.nan, area, float(snr), level)

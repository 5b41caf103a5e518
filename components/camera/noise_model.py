"""Ideal camera mode: the render mode's measurement error, calibrated across D, as a noise model.

Calibration (``python -m components.camera.noise_model``; writes components/data/camera_noise.json).
For each objective / camera / contrast and each true deformation D in ``D_GRID``, cells of
radius R = 5 um (fibroblast, thesis 3.6) are rendered in focus at rest at random sub-pixel
positions and random orientations phi (components.camera.render) and analysed
(components.camera.image_analysis); a fresh background of ``background_frames`` frames every
``frames_per_background`` frames, so that the background's fixed pattern averages out of the
statistics (it is modelled separately, below).  The deformation is treated as the 2-D
tensor d = D (cos 2phi, sin 2phi) (the Fourier cos/sin 2theta amplitudes of the outline); its
error is resolved in the cell's own frame, parallel (the magnitude) and perpendicular (the
orientation: D dphi * 2) to the true d:

    sigma_par(D) = std e_par,  sigma_perp(D) = std e_perp,  <e_par> = k D,

k (``gain_error``) the weighted least-squares slope of the mean parallel error over the grid
(a relative gain error of the contour, measurable only at large D: at D <= 1e-2 the means are
zero within their standard errors, tests/test_image_analysis.py).  At D = 0 the frame is
arbitrary and both sigmas are the isotropic tensor noise sigma_D.

Sampling (:meth:`NoiseModel.measure`).  The measured tensor is the true one plus
(k D + sigma_par g1, sigma_perp g2) in the cell's frame (g Gaussian), plus a fixed
offset drawn once per camera with std sigma_D(D) / sqrt(N_bg) per component: the fixed
pattern of a background averaged over N_bg frames (the background's pixel noise enters
every frame with variance sigma_pixel^2 / N_bg).  From the measured tensor follow the
unsigned D = |d|, the angle = arg(d)/2 and the signed D along the flow axes
(components.cell.reduced.axis_deformation), exactly as the render mode derives them from its
fitted ellipse; so both modes share one estimator, and at D = 0 the unsigned value is
Rayleigh distributed in both.  sigma, bias are interpolated linearly in D between grid
points and held beyond D = 0.1.

Cell size (``--radius``, merged into the same entries).  The contour's gain error grows fast as
the cell shrinks against the blur: k(R) at D = 0.1 (``R_gain``, ``gain_error_R``; rendered as
above, 200 frames per radius) is -9.6 / -2.2 / -0.5 / -0.04 % at R = 3 / 4 / 5 / 7 um for 40x /
60 fps brightfield, -14 / -4.6 / -2.4 / -0.7 % fluorescent, -57 / -19.5 / -4.2 % at 3 / 5 / 7 um
with the 20x / 0.5.  The sampling uses k(R), interpolated in R
(:class:`ContourGain`); the measured radius's bias is tabulated with it and sampled too.  The
camera maps the measured radius back to the true one and divides its D outputs by 1 + k(R)
(the calibrated estimator, components.camera.camera).

Pixel lattice (``--lattice``, merged into the same entries).  Part of the error is not noise: the
contour of a noise-free frame misses the true D by an amount that depends on where the outline
falls on the pixel grid (sub-pixel position, D, orientation): with the 2 px anti-alias filter
(image_analysis step 3) a spread of 1.0e-4 over random positions and orientations at 40x /
60 fps, a tenth of the per-frame sigma (it was 2.9e-4 with the old 1 px filter; the
components/data/camera_noise.json ``sigma_lattice_*``; scenarios/results/classify.md section 2).  A cell at rest at a fresh random position each frame
sees it as white noise (it is part of sigma_par, sigma_perp above); a held cell that shifts by a
few um with each flow step sees a flow-correlated error.  The ideal mode therefore takes the
lattice error of the true cell exactly, from the noise-free render at the cell's position
(:class:`LatticeError`, cached on a 1/32 px, dD 1e-4, 0.01 rad grid), and draws only the rest
as noise: sigma_white^2 = sigma^2 - sigma_lattice^2, sigma_lattice(D) the spread of the
noise-free error over random sub-pixel positions and orientations (``sigma_lattice_par``,
``sigma_lattice_perp``; 64 noise-free frames per D).

Defocus (``--defocus``, merged into the same entries).  A cell a distance dz from the focal
plane is imaged through a defocus disk of radius rho(dz) (components.camera.optics); the
half-level contour of the blurred outline is rounder than the cell, so the measured D is
the true one times a gain g(dz) < 1 (first order: 1 - s^2/R^2 with s^2 = rho^2/4, the disk's
variance, which underestimates the rendered loss), and beyond a few um the cell is lost.
Both are measured in render mode at D = 0.03 (a resting cell) on ``DZ_GRID``: g(dz) =
<D_x measured>/D_x true and the found fraction; the ideal mode multiplies the true tensor
by g(|dz|) / g(0) (g(0) is the in-focus gain error, which the sampling adds on its own) and
finds the cell where the found fraction is >= 1/2.  Not modelled: the
defocus's extra noise, motion-blur biases, outliers.
"""
from __future__ import annotations

import argparse
import bisect
import json
import math
from pathlib import Path

import numpy as np

from components.camera.image_analysis import analyse
from components.camera.render import CellState
from components.cell.reduced import axis_deformation

DATA = Path(__file__).resolve().parents[1] / "data"
NOISE_FILE = DATA / "camera_noise.json"
D_GRID = (0.0, 1e-4, 1e-3, 1e-2, 0.1)
DZ_GRID = (0.0, 1e-6, 2e-6, 3e-6, 4e-6, 5e-6, 7.5e-6, 10e-6, 15e-6, 20e-6)


def noise_key(objective: str, camera: str, contrast: str) -> str:
    return f"{objective}/{camera}/{contrast}"


def axes_for(D: float, R: float) -> tuple[float, float]:
    """Semi-axes with a b = R^2 (area preserved) and (a - b)/(a + b) = D."""
    return R * math.sqrt((1 + D) / (1 - D)), R * math.sqrt((1 - D) / (1 + D))


def rendered_errors(renderer, D: float, n_frames: int, rng, R: float = 5e-6,
                    background_frames: int = 256, frames_per_background: int = 50) -> np.ndarray:
    """Render-mode errors of n frames of a cell of deformation D at random sub-pixel position
    and orientation: rows (dx, dy, e_par, e_perp, da/a, D_x error), found frames only."""
    r = renderer
    a, b = axes_for(D, R)
    out, bg = [], None
    for k in range(n_frames):
        if k % frames_per_background == 0:
            bg = r.background_frame(rng, background_frames)
        x, y = rng.uniform(-1, 1, 2) * r.p
        phi = rng.uniform(-math.pi / 2, math.pi / 2)
        m = analyse(r.render(CellState(x, y, 0.0, a, b, phi), rng), bg, polarity=r.polarity,
                    psf_sigma_px=r.objective.psf_sigma / r.p)
        if not m.found:
            continue
        xo, yo = r.to_object(m.x, m.y)
        out.append((xo - x, yo - y, *tensor_error(m, D, phi)[2:],
                    math.sqrt(m.a * m.b) * r.p / R - 1, m.D_x - axis_deformation(a, b, phi)))
    return np.array(out).reshape(-1, 6)


def tensor_error(m, D: float, phi: float) -> tuple[float, float, float, float]:
    """Error of a measurement ``m`` of a cell (D, phi): lab-frame tensor components (d0, d1) and
    the same resolved parallel / perpendicular to the true deformation."""
    th = -m.angle                      # pixel rows run along -y
    d = m.D * math.cos(2 * th) - D * math.cos(2 * phi), m.D * math.sin(2 * th) - D * math.sin(2 * phi)
    c, s = math.cos(2 * phi), math.sin(2 * phi)
    return d[0], d[1], c * d[0] + s * d[1], -s * d[0] + c * d[1]


class LatticeError:
    """Deformation-tensor error (d0, d1) of the noise-free render of a cell at its position: the
    pixel-lattice part of the render mode's error (module docstring), cached on a grid."""

    def __init__(self, renderer):
        self.r = renderer
        self.bg = self._dn(renderer.expected(None))
        self.cache: dict = {}

    def _dn(self, E: np.ndarray) -> np.ndarray:
        """Expected frame in DN, not rounded: the noisy camera's shot noise (~1 DN and more)
        dithers the ADC's rounding, which a rounded noise-free frame would turn into a
        staircase error of its own."""
        sn = self.r.sensor
        return np.clip(np.clip(E, 0, sn.full_well) / sn.gain + sn.offset, 0, 2 ** sn.bits - 1)

    def __call__(self, x: float, y: float, a: float, b: float, phi: float) -> tuple[float, float]:
        r, q = self.r, self.r.p / 32
        R, D = math.sqrt(a * b), (a - b) / (a + b)
        key = (round(x / q), round(y / q), round(R / q), round(D / 1e-4), round(phi / 0.01))
        if key not in self.cache:
            xq, yq, Rq, Dq, pq = key[0] * q, key[1] * q, key[2] * q, key[3] * 1e-4, key[4] * 0.01
            aq, bq = axes_for(Dq, Rq)
            col, row = r.to_pixel(xq, yq)
            m = analyse(self._dn(r.expected(CellState(xq, yq, r.scene.z_focus, aq, bq, pq))), self.bg,
                        polarity=r.polarity, psf_sigma_px=r.objective.psf_sigma / r.p,
                        hint=(col, row), search_window=int(math.ceil(2 * aq / r.p + 8)))
            self.cache[key] = tensor_error(m, Dq, pq)[:2] if m.found else (0.0, 0.0)
        return self.cache[key]


def lattice_sigma(renderer, n_frames: int = 64, seed: int = 0, R: float = 5e-6, D_grid=D_GRID) -> dict:
    """Spread of the noise-free render error over random sub-pixel positions and orientations,
    parallel and perpendicular to the true deformation, at each D of the grid."""
    rng = np.random.default_rng(seed)
    lat = LatticeError(renderer)
    par, perp = [], []
    for D in D_grid:
        a, b = axes_for(D, R)
        e = []
        for _ in range(n_frames):
            x, y = rng.uniform(-1, 1, 2) * renderer.p
            phi = rng.uniform(-math.pi / 2, math.pi / 2)
            d0, d1 = lat(x, y, a, b, phi)
            c, s = math.cos(2 * phi), math.sin(2 * phi)
            e.append((c * d0 + s * d1, -s * d0 + c * d1))
        e = np.array(e)
        par.append(float(e[:, 0].std()))
        perp.append(float(e[:, 1].std()))
    if D_grid[0] == 0.0:
        par[0] = perp[0] = float(math.sqrt(0.5 * (par[0] ** 2 + perp[0] ** 2)))
    return {"sigma_lattice_par": par, "sigma_lattice_perp": perp}


R_GRID = (3e-6, 3.5e-6, 4e-6, 4.5e-6, 5e-6, 6e-6, 7e-6, 8e-6, 10e-6)


def radius_gain(renderer, n_frames: int = 200, seed: int = 0, D: float = 0.1, R_grid=R_GRID) -> dict:
    """The contour's gain error k(R) = <e_par> / D of a cell of deformation D against its radius,
    rendered at random sub-pixel positions and orientations (module docstring)."""
    rng = np.random.default_rng(seed)
    k, se, r_rel = [], [], []
    for R in R_grid:
        e = rendered_errors(renderer, D, n_frames, rng, R)
        ok = len(e) >= n_frames // 2
        k.append(float(e[:, 2].mean()) / D if ok else 0.0)
        se.append(float(e[:, 2].std() / math.sqrt(max(len(e), 1))) / D)
        r_rel.append(float(e[:, 4].mean()) if ok else 0.0)
    return {"R_gain": list(R_grid), "gain_error_R": k, "gain_error_R_se": se, "radius_error_R": r_rel}


class _Cubic:
    """A piecewise cubic (scipy PPoly, here PCHIP) evaluated at one point in Python floats:
    the interval's polynomial by Horner's rule, as PPoly does, without its array call."""

    def __init__(self, pp):
        self.x = [float(v) for v in pp.x]
        self.c = [[float(v) for v in col] for col in np.asarray(pp.c).T]

    def __call__(self, v: float) -> float:
        i = min(max(bisect.bisect_right(self.x, v) - 1, 0), len(self.c) - 1)
        d = v - self.x[i]
        c0, c1, c2, c3 = self.c[i]
        return ((c0 * d + c1) * d + c2) * d + c3


class ContourGain:
    """The contour's calibrated size errors of a calibration entry, against the true radius R:
    the D gain 1 + k(R) (mean measured D / true D) and the radius bias (mean measured radius
    R_m(R) = R (1 + b(R)): +5.1 % at R = 3 um with the 40x, +11.6 % at 5 um with the 20x).
    Monotone cubic (PCHIP) in R over the radius table (k falls roughly as R^-5 below 6 um, so a
    linear interpolation would over-correct between grid points), held beyond it; the one
    R = 5 um value without a table; no error without a calibration."""

    def __init__(self, entry: dict | None):
        from scipy.interpolate import PchipInterpolator

        self.k0 = float(entry["gain_error"]) if entry and "D" in entry else 0.0
        self._k = self._to_measured = self._to_true = None
        if entry and "R_gain" in entry:
            R = np.asarray(entry["R_gain"], float)
            Rm = R * (1.0 + np.asarray(entry["radius_error_R"], float))
            if np.any(np.diff(Rm) <= 0):
                raise ValueError("measured radius not increasing with the true one in the calibration")
            self._k = _Cubic(PchipInterpolator(R, entry["gain_error_R"])), R[0], R[-1]
            self._to_measured = _Cubic(PchipInterpolator(R, Rm)), R[0], R[-1]
            self._to_true = _Cubic(PchipInterpolator(Rm, R)), Rm[0], Rm[-1]

    def k(self, R: float) -> float:
        """Gain error of the contour's D for a cell of true radius R."""
        if self._k is None:
            return self.k0
        f, lo, hi = self._k
        return float(f(min(max(R, lo), hi)))

    @staticmethod
    def _radius(table, R: float) -> float:
        """A radius map, the same relative error held beyond its table."""
        if table is None:
            return R
        f, lo, hi = table
        Rc = min(max(R, lo), hi)
        return float(f(Rc)) * R / Rc

    def measured_radius(self, R: float) -> float:
        """Mean measured radius of a cell of true radius R."""
        return self._radius(self._to_measured, R)

    def true_radius(self, R_measured: float) -> float:
        """The true radius whose mean measured radius is R_measured (the inverse map)."""
        return self._radius(self._to_true, R_measured)


def defocus_gain(renderer, n_frames: int = 60, seed: int = 0, R: float = 5e-6, D: float = 0.03,
                 dz_grid=DZ_GRID) -> dict:
    """Rendered D gain and found fraction of a cell of deformation D along x against defocus."""
    r = renderer
    rng = np.random.default_rng(seed)
    a, b = axes_for(D, R)
    bg = r.background_frame(rng, 256)
    gain, found = [], []
    for dz in dz_grid:
        Ds = []
        for _ in range(n_frames):
            x, y = rng.uniform(-1, 1, 2) * r.p
            m = analyse(r.render(CellState(x, y, r.scene.z_focus - dz, a, b, 0.0), rng), bg,
                        polarity=r.polarity, psf_sigma_px=r.objective.psf_sigma / r.p)
            if m.found:
                Ds.append(m.D_x)
        found.append(len(Ds) / n_frames)
        gain.append(float(np.mean(Ds)) / D if len(Ds) >= n_frames // 2 else 0.0)
    return {"dz": list(dz_grid), "D_gain": gain, "found_fraction_dz": found}


def calibrate_one(renderer, n_frames: int = 300, seed: int = 0, R: float = 5e-6,
                  D_grid=D_GRID) -> dict:
    """The noise model of one optical set-up (module docstring)."""
    rng = np.random.default_rng(seed)
    rows = {k: [] for k in ("sigma_par", "sigma_perp")}
    pooled, num, den = [], 0.0, 0.0
    for D in D_grid:
        e = rendered_errors(renderer, D, n_frames, rng, R)
        if len(e) < n_frames // 2:
            return {"found_fraction": len(e) / n_frames}
        w = len(e) / max(float(e[:, 2].var()), 1e-30)      # 1 / variance of the mean
        num, den = num + w * D * float(e[:, 2].mean()), den + w * D * D
        rows["sigma_par"].append(float(e[:, 2].std()))
        rows["sigma_perp"].append(float(e[:, 3].std()))
        pooled.append(e)
    if D_grid[0] == 0.0:   # at D = 0 the cell frame is arbitrary: pool both components
        s0 = float(np.sqrt(0.5 * (rows["sigma_par"][0] ** 2 + rows["sigma_perp"][0] ** 2)))
        rows["sigma_par"][0] = rows["sigma_perp"][0] = s0
    e = np.concatenate(pooled)
    return {"D": list(D_grid), **rows, "gain_error": num / den if den > 0 else 0.0,
            "gain_error_se": 1.0 / math.sqrt(den) if den > 0 else 0.0, "sigma_x": float(e[:, 0].std()), "sigma_y": float(e[:, 1].std()),
            "sigma_r_rel": float(e[:, 4].std()), "n_frames": n_frames, "R": R}


class NoiseModel:
    """Samples ideal-mode measurements from a calibration entry (module docstring)."""

    def __init__(self, entry: dict, rng: np.random.Generator, background_frames: int = 256,
                 lattice: LatticeError | None = None):
        self.e = entry
        self.rng = rng
        self.usable = "D" in entry
        self.lattice = lattice if "sigma_lattice_par" in entry else None
        self.contour_gain = ContourGain(entry)
        if self.usable:
            self.grid = np.asarray(entry["D"], float)
            self.fixed = rng.normal(size=2) / math.sqrt(max(background_frames, 1))
            self.has_defocus = "dz" in entry

    def visible(self, dz: float) -> bool:
        """Whether the render mode finds a cell dz out of focus (found fraction >= 1/2)."""
        if not self.has_defocus:
            return True
        return float(np.interp(abs(dz), self.e["dz"], self.e["found_fraction_dz"], right=0.0)) >= 0.5

    def gain(self, dz: float) -> float:
        """Defocus gain relative to the in-focus one: the calibration's D_gain(dz) is the render
        mode's whole <D_x measured> / D_x, whose in-focus part (1 + gain_error, or the exact
        lattice error) :meth:`measure` adds itself; taking D_gain(dz) as it stands counted it
        twice (-0.76e-3 at D = 0.1 for 40x / 60 fps brightfield, 1 - 0.80 (1 - 0.195) = 36 %
        instead of 20 % of D at 20x)."""
        if not self.has_defocus:
            return 1.0
        return float(np.interp(abs(dz), self.e["dz"], self.e["D_gain"])) / self.e["D_gain"][0]

    def _at(self, key: str, D: float) -> float:
        return float(np.interp(D, self.grid, self.e[key]))

    def _white(self, key: str, D: float, exact_lattice: bool) -> float:
        """sigma_key(D), less its lattice part when that is taken exactly."""
        s = self._at(key, D)
        if not exact_lattice:
            return s
        return math.sqrt(max(s ** 2 - self._at(key.replace("sigma_", "sigma_lattice_"), D) ** 2, 0.0))

    def measure(self, x: float, y: float, a: float, b: float, phi: float, dz: float = 0.0) -> dict:
        """Measured x, y (m), semi-axes (m), unsigned D, angle and signed D_x of a true ellipse
        dz out of focus."""
        D = (a - b) / (a + b) * self.gain(dz)
        g = self.rng.normal(size=5)
        sig0 = self._at("sigma_par", 0.0)
        exact = self.lattice is not None and dz == 0.0     # in focus: the lattice error exactly
        e_par = (0.0 if exact else self.contour_gain.k(math.sqrt(a * b)) * D) + self._white("sigma_par", D, exact) * g[0]
        e_perp = self._white("sigma_perp", D, exact) * g[1]
        c, s = math.cos(2 * phi), math.sin(2 * phi)
        lx, ly = self.lattice(x, y, a, b, phi) if exact else (0.0, 0.0)   # holds the gain error
        d0 = D * c + c * e_par - s * e_perp + sig0 * self.fixed[0] + lx
        d1 = D * s + s * e_par + c * e_perp + sig0 * self.fixed[1] + ly
        Dm = min(math.hypot(d0, d1), 0.999)
        ang = 0.5 * math.atan2(d1, d0)
        r = self.contour_gain.measured_radius(math.sqrt(a * b)) * (1 + self.e["sigma_r_rel"] * g[2])
        am, bm = axes_for(Dm, r)
        return {"x_meas": x + self.e["sigma_x"] * g[3], "y_meas": y + self.e["sigma_y"] * g[4],
                "D_meas": axis_deformation(am, bm, ang), "D_abs": Dm, "a_meas": am, "b_meas": bm,
                "angle_meas": ang}


def bias_table(objective: str = "zeiss_40x_0.6", camera: str = "bench_60fps", n_frames: int = 500,
               seed: int = 0, R: float = 5e-6) -> list[dict]:
    """Signed and unsigned D errors of a cell along x at each D of D_GRID, both contrasts
    (64 x 64 ROI, random sub-pixel position, a fresh 256-frame background every 50 frames)."""
    from components.camera.camera import make_renderer
    rows = []
    for contrast in ("fluorescent", "brightfield"):
        r = make_renderer(objective, camera, contrast, roi=(64, 64))
        rng = np.random.default_rng(seed)
        for D in D_GRID:
            a, b = axes_for(D, R)
            e, eu = [], []
            for k in range(n_frames):
                if k % 50 == 0:
                    bg = r.background_frame(rng, 256)
                m = analyse(r.render(CellState(*(rng.uniform(-1, 1, 2) * r.p), 0.0, a, b), rng), bg,
                            polarity=r.polarity, psf_sigma_px=r.objective.psf_sigma / r.p)
                if m.found:
                    e.append(m.D_x - D)
                    eu.append(m.D - D)
            e, eu = np.array(e), np.array(eu)
            rows.append(dict(contrast=contrast, D=D, n=len(e), signed_bias=float(e.mean()),
                             se=float(e.std() / math.sqrt(len(e))), sigma=float(e.std()),
                             unsigned_bias=float(eu.mean())))
    return rows


def load(key: str) -> dict | None:
    table = json.loads(NOISE_FILE.read_text())["models"] if NOISE_FILE.exists() else {}
    return table.get(key)


def calibrate(n_frames: int = 300, seed: int = 0, path: Path = NOISE_FILE, defocus: bool = False,
              lattice: bool = False, radius: bool = False) -> dict:
    """Calibrate every objective / camera / contrast; ``defocus`` (``lattice``, ``radius``) adds
    the defocus (pixel-lattice, cell-size) tables to the existing file's entries instead."""
    from components.camera.camera import load_catalogue, make_renderer
    cat = load_catalogue()
    extra = "defocus" if defocus else "lattice" if lattice else "radius" if radius else None
    tables = {"defocus": lambda r: defocus_gain(r, max(n_frames // 5, 20), seed),
              "lattice": lambda r: lattice_sigma(r, 64, seed),
              "radius": lambda r: radius_gain(r, max(n_frames * 2 // 3, 20), seed)}
    models = json.loads(path.read_text())["models"] if extra else {}
    for cam in cat["cameras"]:
        for obj in cat["objectives"]:
            for contrast in ("fluorescent", "brightfield"):
                key = noise_key(obj, cam, contrast)
                r = make_renderer(obj, cam, contrast)
                if extra is None:
                    models[key] = calibrate_one(r, n_frames, seed)
                elif "D" in models.get(key, {}):
                    models[key].update(tables[extra](r))
    cmd = f"python -m components.camera.noise_model --frames {n_frames} --seed {seed}"
    if extra:
        cmd = json.loads(path.read_text())["command"] + f"; {cmd} --{extra}"
    out = {"command": cmd,
           "description": "render-mode errors of an in-focus cell at rest, R = 5 um, at each D of 'D' "
                          "(random sub-pixel position and orientation; 256-frame backgrounds, a fresh "
                          "one every 50 frames): tensor error parallel (sigma_par, mean = gain_error "
                          "* D) and perpendicular (sigma_perp) to the true deformation; centroid sigma_x, "
                          "sigma_y (m); relative size error sigma_r_rel; with --defocus: D_gain and "
                          "found_fraction_dz of a D = 0.03 cell at defocus dz (m); with --lattice: "
                          "sigma_lattice_par, sigma_lattice_perp, the noise-free error's spread over sub-pixel "
                          "positions and orientations; with --radius: gain_error_R (+- gain_error_R_se), the "
                          "mean parallel error / D of a D = 0.1 cell of radius R_gain (m), and radius_error_R, "
                          "its mean relative radius error",
           "models": models}
    path.write_text(json.dumps(out, indent=1))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="ideal-mode noise calibration against the render mode")
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--defocus", action="store_true", help="add the defocus gain tables to the file")
    ap.add_argument("--lattice", action="store_true", help="add the pixel-lattice tables to the file")
    ap.add_argument("--radius", action="store_true", help="add the gain-error-against-radius tables to the file")
    ap.add_argument("--bias-table", action="store_true", help="print the signed / unsigned D bias table")
    args = ap.parse_args(argv)
    if args.bias_table:
        print("| contrast | D | frames | signed D - D | s.e. | sigma per frame | unsigned D - D |")
        print("|---|---|---|---|---|---|---|")
        for r in bias_table(n_frames=args.frames, seed=args.seed):
            print(f"| {r['contrast']} | {r['D']:g} | {r['n']} | {r['signed_bias']:+.2e} | {r['se']:.1e} | "
                  f"{r['sigma']:.2e} | {r['unsigned_bias']:+.2e} |")
        return 0
    out = calibrate(args.frames, args.seed, defocus=args.defocus, lattice=args.lattice, radius=args.radius)
    for k, v in out["models"].items():
        print(k, {kk: ([f"{x:.3g}" for x in vv] if isinstance(vv, list) else vv) for kk, vv in v.items()})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Microscope optics: diffraction, defocus and pixel sampling of the cell stretcher's camera.

Sources: thesis section 4.4 (eqs. 4.14-4.21), appendices I and J; Meinhart & Wereley (2003);
Zhang, Zerubia & Olivo-Marin (2007) for the Gaussian approximation of the Airy PSF.

Everything is in the *object plane* and in SI units.

Diffraction (eq. 4.14-4.16, appendix J).  For an infinity-corrected objective of numerical
aperture NA (eq. I.1, NA = n sin(theta)) at wavelength lambda the Airy disk has its first
dark ring at radius

    r_airy = 0.61 lambda / NA                         (object plane)
    d_s_inf = 2.44 M lambda f#,  f# = 1 / (2 NA)      (image plane, diameter) = 1.22 M lambda / NA

Table 4.1 of the thesis (from Meinhart & Wereley) is consistent with f# = 1/(2 NA)
(40x/0.6: 40.3 um); the thesis's text uses eq. 4.18 (f# = 1/NA) and gets 84.1 um, twice
too large (:func:`airy_diameter_image_plane` reproduces both).  The PSF is modelled as
the best-fit Gaussian of the Airy intensity, sigma = 0.21 lambda / NA (Zhang et al. 2007).

Defocus (4.4.2, eq. 4.21).  A point a distance dz from the focal plane is imaged, by
geometric optics, as a uniform disk ("pillbox") of radius

    rho(dz) = |dz_opt| tan(theta),  sin(theta) = NA / n_immersion,
    dz_opt  = dz * n_immersion / n_sample            (paraxial apparent depth)

so a cell in water (n_sample = 1.33) seen through a dry objective looks less defocused
than its geometric distance.  The total PSF is the pillbox convolved with the diffraction
Gaussian.  Eq. 4.21,  z_field = lambda n / NA^2 + n e / (M NA),  is the depth over which
the image stays sharp: its second term is exactly the |dz| range over which the small-angle
blur diameter 2 |dz| NA / n stays below one object-plane pixel e / M, so the pillbox model
and eq. 4.21 agree (:func:`depth_of_field`).  Equation 4.20 (lambda / (2 NA^2)) is the
wave-optical depth of focus.

Pixel integration (4.4.3).  A sensor pixel of pitch e at magnification M integrates the
object-plane irradiance over a square of side p = e / M (binning b multiplies p by b).
Rendering uses an anti-aliased supersampled grid (factor s) that is block-averaged to
pixels.  Transfer functions (Fourier transforms, spatial frequency f in cycles/m):

    Gaussian:   exp(-2 pi^2 sigma^2 |f|^2)
    pillbox:    2 J1(2 pi rho |f|) / (2 pi rho |f|)
    line (motion over length L along unit vector u):  sinc(L f.u)   (numpy's sinc)

Assumptions: incoherent imaging (fluorescence; brightfield treated as incoherent
absorption contrast), aberration-free objective, shift-invariant PSF, no vignetting.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.fft
from scipy.special import j1

GAUSS_AIRY_SIGMA = 0.21  # sigma = 0.21 lambda / NA, best Gaussian fit of the Airy PSF


@dataclass(frozen=True)
class Objective:
    """An objective and sensor pairing; all lengths in m."""

    magnification: float = 40.0
    na: float = 0.6
    wavelength: float = 517e-9          # CellTracker Green emission (4.4, 5.1.1)
    n_immersion: float = 1.0            # dry objective (4.4.2)
    n_sample: float = 1.33              # water in the channel (assumption)
    pixel_pitch: float = 24.8e-6        # sensor pixel (4.4.2)
    binning: int = 1

    def __post_init__(self):
        if not 0 < self.na < self.n_immersion:
            raise ValueError(f"NA must lie in (0, n_immersion): {self.na}")
        if self.magnification <= 0 or self.pixel_pitch <= 0 or self.binning < 1:
            raise ValueError("magnification, pixel pitch must be > 0 and binning >= 1")

    @property
    def pixel_size(self) -> float:
        """Object-plane pixel p = b e / M (4.4.3: 24.8 um / 40 = 0.62 um)."""
        return self.binning * self.pixel_pitch / self.magnification

    @property
    def airy_radius(self) -> float:
        """First dark ring radius in the object plane, 0.61 lambda / NA."""
        return 0.61 * self.wavelength / self.na

    @property
    def psf_sigma(self) -> float:
        """Gaussian sigma of the in-focus PSF, 0.21 lambda / NA."""
        return GAUSS_AIRY_SIGMA * self.wavelength / self.na

    @property
    def half_angle(self) -> float:
        return math.asin(self.na / self.n_immersion)

    def defocus_radius(self, dz: float) -> float:
        """Geometric blur radius rho = |dz| (n_imm / n_sample) tan(theta)."""
        return abs(dz) * self.n_immersion / self.n_sample * math.tan(self.half_angle)

    def defocus_for_radius(self, rho: float) -> float:
        """Inverse of :meth:`defocus_radius`: |dz| giving a blur radius rho."""
        return rho * self.n_sample / (self.n_immersion * math.tan(self.half_angle))

    def depth_of_field(self) -> float:
        return depth_of_field(self.wavelength, self.na, self.magnification,
                              self.binning * self.pixel_pitch, self.n_immersion)


def depth_of_focus(wavelength: float, na: float) -> float:
    """Eq. 4.20: z_focus = lambda / (2 NA^2) (0.718 um for 40x/0.6, 517 nm)."""
    return wavelength / (2.0 * na ** 2)


def depth_of_field(wavelength: float, na: float, magnification: float, pixel_pitch: float,
                   n: float = 1.0) -> float:
    """Eq. 4.21: z_field = lambda n / NA^2 + n e / (M NA) (2.47 um for 40x/0.6)."""
    return wavelength * n / na ** 2 + n * pixel_pitch / (magnification * na)


def airy_diameter_image_plane(wavelength: float, na: float, magnification: float,
                              thesis_fnumber: bool = False) -> float:
    """Eq. 4.16, d_s_inf = 2.44 M lambda f#, with f# = 1/(2 NA) or the thesis's 1/NA (4.18)."""
    fnum = 1.0 / na if thesis_fnumber else 1.0 / (2.0 * na)
    return 2.44 * magnification * wavelength * fnum


def effective_image_diameter(d_particle: float, wavelength: float, na: float,
                             magnification: float, thesis_fnumber: bool = False) -> float:
    """Eq. 4.19: d_e = sqrt(M^2 d_p^2 + d_s_inf^2) (image plane)."""
    ds = airy_diameter_image_plane(wavelength, na, magnification, thesis_fnumber)
    return math.hypot(magnification * d_particle, ds)


def _psf_otf(fx, fy, sigma, rho):
    """OTF of Gaussian(sigma) * pillbox(rho)."""
    f2 = fx ** 2 + fy ** 2
    H = np.exp(-2.0 * math.pi ** 2 * sigma ** 2 * f2)
    if rho > 0:
        q = 2.0 * math.pi * rho * np.sqrt(f2)
        with np.errstate(invalid="ignore", divide="ignore"):
            P = np.where(q > 1e-8, 2.0 * j1(q) / np.where(q > 1e-8, q, 1.0), 1.0 - q ** 2 / 8)
        H = H * P
    return H


@lru_cache(maxsize=64)
def _grid_otf(ny: int, nx: int, h: float, sigma: float, rho: float):
    """(fx, fy, PSF OTF) of an ny x nx grid of spacing h, read-only: a camera renders the same
    patch size at the same focus frame after frame (only the motion kernel changes)."""
    fx = np.fft.rfftfreq(nx, d=h)[None, :]
    fy = np.fft.fftfreq(ny, d=h)[:, None]
    H = _psf_otf(fx, fy, sigma, rho)
    for arr in (fx, fy, H):
        arr.flags.writeable = False
    return fx, fy, H


def blur(image: np.ndarray, h: float, sigma: float, rho: float = 0.0,
         motion: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    """Convolve a grid of spacing h (m) with the PSF and motion kernel (periodic FFT).

    The caller pads the grid by at least 4 sigma + rho + |motion| / 2 so nothing wraps.
    Grid axes: rows are -y (image convention), columns +x; ``motion`` is (Lx, Ly) in the
    object frame.
    """
    ny, nx = image.shape
    fx, fy, H = _grid_otf(ny, nx, float(h), float(sigma), float(rho))
    # rows increase downwards = -y, so the kernel's y component flips sign
    Lx, Ly = motion[0], -motion[1]
    if Lx or Ly:
        H = H * np.sinc(Lx * fx + Ly * fy)
    return scipy.fft.irfft2(scipy.fft.rfft2(image) * H, s=image.shape)


def bin_pixels(image: np.ndarray, s: int) -> np.ndarray:
    """Block-average s x s sub-samples into pixels (pixel integration)."""
    ny, nx = image.shape
    return image[: ny - ny % s, : nx - nx % s].reshape(ny // s, s, nx // s, s).mean(axis=(1, 3))

"""The analysis window's pixels compiled to C: the expected image and the sensor in one call.

What :meth:`components.camera.render.Renderer.window_frame` asks of it, for the H x W window of
a frame (the renderer's equations, module docstring of components.camera.render):

- **Expected photo-electrons** E = E_bg, and on the cell's patch (clipped to the window)

      fluorescent:  E = E_bg + (t_exp p^2 phi_cell (NA/0.6)^2) I(r) C_px
      brightfield:  E = E_bg (1 - k_cell C_px),

  with C_px the cell's cached profile (render.CellProfile) at the pixel centres: the sum of the
  frame's small kernel (the cubic B-spline weights of the motion's 2-point Gauss-Legendre
  points, made here by CellProfile.kernel's operations in its order, so bit-equal) against the
  spline coefficients at stride s: CellProfile.evaluate's ``tensordot`` products summed in
  another order (round-off; Renderer.expected's operations otherwise in its order).
- **Shot noise** K ~ Poisson(max(E, 0)), drawn exactly, by inversion, from the run's numpy
  Generator (its bit generator's ``next_double``, numpy's C interface
  ``BitGenerator.ctypes``), so a seed reproduces a run.  A sum of independent Poisson counts is
  the Poisson count of the summed mean, so the mean is split exactly (Sterbenz: each
  subtraction is exact in floating point) into parts drawn independently:

      lambda = 16384 q + 64 j + n + f,   (64 j only for lambda >= 1024), n integer, 0 <= f < 1,

  Poisson(16384) q times and Poisson(64 j), Poisson(n) each by one uniform u and the inverse
  of its tabulated CDF (the smallest k with u < F(k), a guide table of as many cells as the
  table has values: ~1-2 comparisons), Poisson(f) by sequential inversion from
  P(0) = exp(-f) (one uniform, 1 + f comparisons on average; exp(-f) as a table of
  exp(-j / 256) times the Taylor series of the rest to its fifth power, error < 1e-17).  A
  table holds the probabilities of k = k_lo .. k_hi, where p(k) / p(mode) >= 1e-20 (mass left
  out < 1e-18), made by the
  recurrences p(k +- 1) = p(k) (n / (k + 1) or k / n) from the mode and normalised by their
  sum in long double (no lgamma: its cancellation error at large n would not matter either, it
  divides out); its last CDF value is set to 1, so the search always ends.  The CDF is exact
  to ~1e-15: the sampler is exact to the resolution of the uniform (2^-53), as numpy's own
  inversion for means below 10 is.  Tables are made the first time a mean needs them and kept
  for the process (at most 1024 integer and 241 coarse means: ~10 MB in the worst case, a
  fluorescent 60 fps window's ~200 tables ~0.5 MB; they then miss the cache, which is why
  the pre-scan's 3840 bins of 130-370 e- are left to numpy, Renderer.draw_binned); the
  library is loaded with ctypes.PyDLL, so calls hold the GIL and the lazily filled cache is
  never written by two threads.
- **Read noise, full well and ADC**: N = clip(K + sigma_read z, 0, full_well), z the standard
  normals drawn by numpy before the call (``Generator.standard_normal``), and
  DN = clip(rint(N / g + offset), 0, 2^bits - 1), as Renderer.to_dn (rint: round half to
  even, the default rounding mode).

The draws differ from Renderer.digitise's (numpy's PTRS for means >= 10) but come from the same
distribution: tests/test_camera_compiled_frame.py checks the counts' mean, variance and a chi-square
goodness of fit against Poisson over the window's range of means, and the expected image
against Renderer.expected to round-off.  Built and cached by
``cosim.masters.compiled_rodas.shared_library`` (content hash of the source and the command).
"""
from __future__ import annotations

import ctypes
import logging
import subprocess
from functools import lru_cache

import numpy as np

from cosim.masters.compiled_rodas import shared_library

log = logging.getLogger(__name__)
FLAGS = ("-O2", "-shared", "-fPIC", "-ffp-contract=off")

SOURCE = r"""
/* the analysis window's expected image and sensor (components.camera.compiled_frame) */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

typedef struct bitgen {             /* numpy/random/bitgen.h */
  void *state;
  uint64_t (*next_uint64)(void *st);
  uint32_t (*next_uint32)(void *st);
  double (*next_double)(void *st);
  uint64_t (*next_raw)(void *st);
} bitgen_t;

typedef struct { long k_lo; int size; double *cdf; int *guide; } table_t;

enum { N_INT = 1024, STEP = 64, LARGE = 16384, N_COARSE = LARGE / STEP };
static table_t *integer_tables[N_INT], *coarse_tables[N_COARSE + 1];
#define TAIL 1e-20

/* the inverse-CDF table of Poisson(n), n a whole number >= 1 */
static table_t *make_table(double n) {
  long m = (long)n, lo = m, hi = m;
  double q = 1.0;
  while (lo > 0) { double p = q * (double)lo / n; if (p < TAIL) break; q = p; lo--; }
  q = 1.0;
  for (;;) { double p = q * n / (double)(hi + 1); if (p < TAIL) break; q = p; hi++; }
  int size = (int)(hi - lo + 1);
  table_t *t = malloc(sizeof(table_t));
  double *pk = malloc(sizeof(double) * size);
  if (!t || !pk) { free(t); free(pk); return NULL; }
  t->cdf = malloc(sizeof(double) * size);
  t->guide = malloc(sizeof(int) * size);
  if (!t->cdf || !t->guide) { free(t->cdf); free(t->guide); free(t); free(pk); return NULL; }
  pk[m - lo] = 1.0;
  for (long k = m; k > lo; k--) pk[k - 1 - lo] = pk[k - lo] * (double)k / n;
  for (long k = m; k < hi; k++) pk[k + 1 - lo] = pk[k - lo] * n / (double)(k + 1);
  long double total = 0.0L, acc = 0.0L;
  for (int i = 0; i < size; i++) total += pk[i];
  for (int i = 0; i < size; i++) { acc += pk[i]; t->cdf[i] = (double)(acc / total); }
  t->cdf[size - 1] = 1.0;
  for (int j = 0, i = 0; j < size; j++) {       /* guide[j]: the first i with cdf[i] > j / size */
    while (t->cdf[i] <= (double)j / size) i++;
    t->guide[j] = i;
  }
  t->k_lo = lo; t->size = size;
  free(pk);
  return t;
}

static table_t *table_for(table_t **cache, int index, double n) {
  if (!cache[index]) cache[index] = make_table(n);
  return cache[index];
}

static inline long draw_table(const table_t *t, double u) {
  int i = t->guide[(int)(u * t->size)];
  while (t->cdf[i] <= u) i++;
  return t->k_lo + i;
}

/* exp(-f), 0 <= f < 1: exp(-j / 256) from a table times exp(-d), d = f - j / 256 < 1 / 256, by its
   Taylor series to d^5 (the next term < 5e-18) */
enum { N_EXP = 256 };
static double exp_table[N_EXP];
static int exp_table_made = 0;

static inline double exp_minus(double f) {
  if (!exp_table_made) {
    for (int j = 0; j < N_EXP; j++) exp_table[j] = exp(-(double)j / N_EXP);
    exp_table_made = 1;
  }
  int j = (int)(f * N_EXP);
  double d = f - (double)j / N_EXP;
  return exp_table[j] * (1.0 - d * (1.0 - d / 2.0 * (1.0 - d / 3.0 * (1.0 - d / 4.0 * (1.0 - d / 5.0)))));
}

/* Poisson(f), 0 < f < 1, by sequential inversion */
static inline long draw_small(double f, double u) {
  double p = exp_minus(f), F = p;
  long k = 0;
  while (u >= F && p > 0.0) { k++; p *= f / (double)k; F += p; }
  return k;
}

/* an exact Poisson(lam) count (module docstring), -1 when a table cannot be allocated, -2 for
   a mean that is not a number or above 1e10 */
static long poisson(bitgen_t *bg, double lam) {
  long k = 0;
  table_t *t;
  if (lam != lam || lam > 1e10) return -2;
  if (!(lam > 0.0)) return 0;
  while (lam >= LARGE) {
    if (!(t = table_for(coarse_tables, N_COARSE, (double)LARGE))) return -1;
    k += draw_table(t, bg->next_double(bg->state));
    lam -= LARGE;
  }
  if (lam >= N_INT) {
    int j = (int)(lam / STEP);
    if (!(t = table_for(coarse_tables, j, (double)j * STEP))) return -1;
    k += draw_table(t, bg->next_double(bg->state));
    lam -= (double)j * STEP;
  }
  int n = (int)lam;
  if (n > 0) {
    if (!(t = table_for(integer_tables, n, (double)n))) return -1;
    k += draw_table(t, bg->next_double(bg->state));
    lam -= n;
  }
  if (lam > 0.0) k += draw_small(lam, bg->next_double(bg->state));
  return k;
}

/* counts[i] ~ Poisson(lam[i]); returns 0, or poisson's error */
int poisson_draws(bitgen_t *bg, const double *lam, int n, int64_t *counts) {
  for (int i = 0; i < n; i++) {
    long k = poisson(bg, lam[i]);
    if (k < 0) return (int)k;
    counts[i] = k;
  }
  return 0;
}

static void bspline_weights(double f, double *w) {     /* render._bspline_weights */
  double g = 1.0 - f, f2 = f * f, f3 = f * f * f;
  w[0] = g * g * g / 6.0; w[1] = (3.0 * f3 - 6.0 * f2 + 4.0) / 6.0;
  w[2] = (-3.0 * f3 + 3.0 * f2 + 3.0 * f + 1.0) / 6.0; w[3] = f3 / 6.0;
}

enum { KMAX = 48 };

/* The H x W window at ROI row ra, column ca: E its expected photo-electrons, dn its DN.
   bgE, illum: the ROI's background and illumination (rows `stride` apart).  With a cell
   (have_cell), its patch r0..r1-1, c0..c1-1 (ROI rows, columns) from the profile coef (N0 x N1,
   s nodes a pixel, node k at offset (k - K) h from the centre (cx, cy)), motion (Lx, Ly) over m
   sub-segments (2-point Gauss-Legendre each; m = 0: none), (x0, y0) the centre of the patch's
   first pixel: render.CellProfile.kernel's kernel, the same operations in the same order.
   Then the sensor: z the read noise's standard normals.  Returns 0; 1 when the patch leaves
   the profile's grid (nothing drawn); poisson's error. */
int window_frame(bitgen_t *bg, int H, int W, int ra, int ca, const double *bgE, const double *illum, int stride,
                 int have_cell, int r0, int r1, int c0, int c1, const double *coef, int N0, int N1, int s,
                 double h, int K, double x0, double y0, double cx, double cy, double Lx, double Ly, int m,
                 int fluorescent, double gain, double k_cell, const double *z, double read_noise,
                 double full_well, double adc_gain, double offset, double max_dn, double *E, uint16_t *dn) {
  static const double gauss2[2] = {0.5 - 0.5 / 1.7320508075688772, 0.5 + 0.5 / 1.7320508075688772};
  double kernel[KMAX * KMAX];
  int kh = 0, kw = 0, w0 = 0, u0 = 0;
  if (have_cell) {
    int ntau = m == 0 ? 1 : 2 * m, iw[2 * KMAX], iu[2 * KMAX];
    double tw[2 * KMAX], tu[2 * KMAX];
    if (ntau > 2 * KMAX) return 1;
    for (int q = 0; q < ntau; q++) {
      double tau = m == 0 ? 0.0 : ((double)(q / 2) + gauss2[q % 2]) / m - 0.5;
      tw[q] = -(y0 - (cy + tau * Ly)) / h + K;
      tu[q] = (x0 - (cx + tau * Lx)) / h + K;
      iw[q] = (int)floor(tw[q]); iu[q] = (int)floor(tu[q]);
    }
    int wmin = iw[0], wmax = iw[0], umin = iu[0], umax = iu[0];
    for (int q = 1; q < ntau; q++) {
      wmin = iw[q] < wmin ? iw[q] : wmin; wmax = iw[q] > wmax ? iw[q] : wmax;
      umin = iu[q] < umin ? iu[q] : umin; umax = iu[q] > umax ? iu[q] : umax;
    }
    w0 = wmin - 1; u0 = umin - 1; kh = wmax + 3 - w0; kw = umax + 3 - u0;
    if (kh > KMAX || kw > KMAX) return 1;
    int nr = r1 - r0, nc = c1 - c0;
    if (w0 < 0 || u0 < 0 || w0 + kh + s * (nr - 1) > N0 || u0 + kw + s * (nc - 1) > N1) return 1;
    for (int i = 0; i < kh * kw; i++) kernel[i] = 0.0;
    for (int q = 0; q < ntau; q++) {
      double bw[4], bu[4];
      bspline_weights(tw[q] - iw[q], bw);
      bspline_weights(tu[q] - iu[q], bu);
      for (int a = 0; a < 4; a++) for (int b = 0; b < 4; b++)
        kernel[(iw[q] - 1 - w0 + a) * kw + iu[q] - 1 - u0 + b] += bw[a] * bu[b];
    }
    for (int i = 0; i < kh * kw; i++) kernel[i] /= ntau;
  }
  for (int i = 0; i < H; i++) for (int j = 0; j < W; j++) E[i * W + j] = bgE[(ra + i) * stride + ca + j];
  if (have_cell) {
    int rr0 = r0 > ra ? r0 : ra, rr1 = r1 < ra + H ? r1 : ra + H;
    int cc0 = c0 > ca ? c0 : ca, cc1 = c1 < ca + W ? c1 : ca + W;
    for (int i = rr0; i < rr1; i++) for (int j = cc0; j < cc1; j++) {
      const double *c = coef + (long)(w0 + s * (i - r0)) * N1 + u0 + s * (j - c0);
      double acc = 0.0;
      for (int a = 0; a < kh; a++) for (int b = 0; b < kw; b++) acc += kernel[a * kw + b] * c[(long)a * N1 + b];
      double *e = E + (i - ra) * W + j - ca;
      if (fluorescent) *e += gain * illum[i * stride + j] * acc;
      else *e *= (1.0 - k_cell * acc);
    }
  }
  for (int i = 0; i < H * W; i++) {
    long k = poisson(bg, E[i] > 0.0 ? E[i] : 0.0);
    if (k < 0) return (int)k;
    double N = (double)k + read_noise * z[i];
    N = N < 0.0 ? 0.0 : (N > full_well ? full_well : N);
    double d = nearbyint(N / adc_gain + offset);
    dn[i] = (uint16_t)(d < 0.0 ? 0.0 : (d > max_dn ? max_dn : d));
  }
  return 0;
}
"""


@lru_cache(maxsize=1)
def library():
    """The compiled window frame (ctypes.PyDLL: its calls hold the GIL), or None (logged) when no
    C compiler works."""
    try:
        path, _ = shared_library(SOURCE, "camera", FLAGS)
        lib = ctypes.PyDLL(str(path))
    except (OSError, subprocess.SubprocessError) as exc:
        detail = getattr(exc, "stderr", None) or exc
        log.warning("no compiled window frame (%s); numpy draws the window", str(detail).strip()[:300])
        return None
    p, i, d = ctypes.c_void_p, ctypes.c_int, ctypes.c_double
    lib.window_frame.argtypes = [p, i, i, i, i, p, p, i, i, i, i, i, i, p, i, i, i, d, i, d, d, d, d, d, d, i, i, d, d,
                                 p, d, d, d, d, d, p, p]
    lib.poisson_draws.argtypes = [p, p, i, p]
    lib.window_frame.restype = lib.poisson_draws.restype = i
    return lib


def _bitgen(rng: np.random.Generator) -> int:
    """Address of the Generator's bitgen_t (numpy's C interface to its bit generator)."""
    return rng.bit_generator.ctypes.bit_generator.value


def poisson(lib, rng: np.random.Generator, lam: np.ndarray) -> np.ndarray:
    """Exact Poisson counts (int64) of the means lam (float64 array) by the compiled sampler."""
    lam = np.ascontiguousarray(lam, dtype=float)
    counts = np.empty(lam.shape, np.int64)
    _check(lib.poisson_draws(_bitgen(rng), lam.ctypes.data, lam.size, counts.ctypes.data))
    return counts


def _check(code: int) -> None:
    if code == -1:
        raise MemoryError("the compiled Poisson sampler could not allocate a table")
    if code == -2:
        raise ValueError("a Poisson mean is not a number or above 1e10")


def window_frame(lib, rng: np.random.Generator, region: tuple[int, int, int, int], E_bg: np.ndarray,
                 illum: np.ndarray, cell_patch, fluorescent: bool, gain: float, k_cell: float,
                 sensor) -> tuple[np.ndarray, np.ndarray] | None:
    """(DN, E) of the window ``region`` = (ra, ca, H, W) (module docstring), or None when the
    cell's patch leaves its profile's grid (the normals are then drawn, nothing else).  E_bg,
    illum: C-contiguous arrays of one shape (the ROI's, or the window's own E with region
    (0, 0, H, W)); ``cell_patch`` = (r0, r1, c0, c1, profile, x0, y0, cx, cy, Lx, Ly, m), or None
    (no cell light in the window); ``sensor`` a SensorParams.  The read noise's normals are
    drawn first, then the shot noise."""
    ra, ca, H, W = region
    if not (E_bg.flags.c_contiguous and illum.flags.c_contiguous and E_bg.shape == illum.shape):
        raise ValueError("E_bg and illum must be C-contiguous arrays of one shape")
    z = rng.standard_normal(H * W)
    E = np.empty((H, W))
    dn = np.empty((H, W), np.uint16)
    if cell_patch is None:
        have, r0, r1, c0, c1, coef, N0, N1, s, h, K = 0, 0, 0, 0, 0, None, 0, 0, 0, 0.0, 0
        x0 = y0 = cx = cy = Lx = Ly = 0.0
        m = 0
    else:
        r0, r1, c0, c1, prof, x0, y0, cx, cy, Lx, Ly, m = cell_patch
        have, coef, (N0, N1), s, h, K = 1, prof.coef.ctypes.data, prof.coef.shape, prof.s, prof.h, prof.K
    code = lib.window_frame(_bitgen(rng), H, W, ra, ca, E_bg.ctypes.data, illum.ctypes.data, E_bg.shape[1], have,
                            r0, r1, c0, c1, coef, N0, N1, s, h, K, x0, y0, cx, cy, Lx, Ly, m, int(fluorescent), gain,
                            k_cell, z.ctypes.data, sensor.read_noise, sensor.full_well, sensor.gain, sensor.offset,
                            float(2 ** sensor.bits - 1), E.ctypes.data, dn.ctypes.data)
    if code == 1:
        return None
    _check(code)
    return dn, E

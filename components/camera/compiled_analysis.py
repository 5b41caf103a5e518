"""The window stages of :func:`components.camera.image_analysis.analyse` compiled to C.

One C call does, on the background-subtracted window g (H x W, float64), what the Python path
does in ~30 numpy / scipy / scikit-image calls (steps 2-6 of the image_analysis docstring):

- the background median (np.percentile of g[::2, ::2], linear interpolation, its two order
  statistics by selection, the values a sort gives) and the noise
  sigma_n^2 = <(g[i, j+1] - g[i, j])^2> / 2 over the even rows;
- the separable Gaussian denoising as scipy.ndimage.correlate1d, axis 0 then 1, mode
  "reflect" (half-sample symmetric), in scipy's order for symmetric weights
  (out = w_0 x_i + sum_{j=r..1} w_j (x_{i-j} + x_{i+j})), so the denoised window is scipy's bit
  for bit; the weights are image_analysis's (passed in, not recomputed);
- Otsu's threshold on den[::2, ::2] (image_analysis._otsu: 256 bins, the same cumulative sums
  in the same order), floored at median + min_snr sigma_d;
- 8-connected labels of den > t in raster order of each component's first pixel (scipy's
  numbering), the largest (the first of equal areas, np.argmax), its bounding box and the
  side test, its 4-connected holes filled (a complement component not touching the box's
  border), the 95th percentile of den over it (np.percentile), the edge level;
- marching squares at that level on the crop (box + 3 px) with scikit-image's cases and
  saddle rule (``fully_connected="low"``) and its crossing points
  (c + (level - v_0) / (v_1 - v_0) along an edge); the contours are the connected sets of
  segments (two segments are joined where they share a crossed edge, which is where
  find_contours joins them: the two squares of an edge compute its point from the same two
  values); the longest (most segments, the first of equal length in find_contours' order,
  i.e. by its first segment in raster order) gives its crossing points.  Where a crop value
  equals the level exactly, a crossing lies on a pixel centre and find_contours joins by
  coordinates what an edge test would not: the call then returns "tie" and the Python path
  measures the frame.

The points are returned (col, row) in window coordinates, without find_contours' repeated
first point of a closed contour; the caller fits the ellipse (the same Python code as the
reference path), so a compiled measurement differs from the Python one only by the summation
order of the fit's scatter matrix (round-off; tests/test_compiled_analysis.py checks it frame
by frame, and that the Python path is used without a compiler).  Pure C with the standard
library; built and cached by ``cosim.masters.compiled_rodas.shared_library`` (content hash of the
source and the compiler command, ``COSIM_CACHE_DIR``); ``-ffp-contract=off`` keeps the compiler
from fusing multiply-adds, which would change the denoised image's last bits.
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

FIT, NO_OBJECT, TOO_SMALL, EDGE, NO_CONTOUR, TIE = range(6)
STATUS = {NO_OBJECT: "no_object", TOO_SMALL: "too_small", EDGE: "edge", NO_CONTOUR: "fit_failed"}
N_OUT = 14    # out: median, sigma_d, snr, area, level, number of points, conic (6), Sampson rms, fitted

SOURCE = r"""
/* window stages of components.camera.image_analysis (components.camera.compiled_analysis) */
#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { FIT, NO_OBJECT, TOO_SMALL, EDGE, NO_CONTOUR, TIE, NO_MEMORY };

/* the k-th smallest of v[0..n) by Hoare's selection (Wirth's form): afterwards
   v[0..k) <= v[k] <= v[k+1..n) */
static double select_kth(double *v, int n, int k) {
  int l = 0, r = n - 1;
  while (l < r) {
    double x = v[k];
    int i = l, j = r;
    do {
      while (v[i] < x) i++;
      while (x < v[j]) j--;
      if (i <= j) { double t = v[i]; v[i] = v[j]; v[j] = t; i++; j--; }
    } while (i <= j);
    if (j < k) l = i;
    if (k < i) r = j;
  }
  return v[k];
}

/* np.percentile(v, q) (linear): the two order statistics it interpolates, by selection (the
   same values as a sort); reorders v */
static double percentile(double *v, int n, double q) {
  double k = q / 100.0 * (n - 1);
  int i = (int)floor(k);
  if (i >= n - 1) {
    double m = v[0];
    for (int j = 1; j < n; j++) if (v[j] > m) m = v[j];
    return m;
  }
  double lo = select_kth(v, n, i), hi = v[i + 1];
  for (int j = i + 2; j < n; j++) if (v[j] < hi) hi = v[j];
  return lo + (k - i) * (hi - lo);
}

/* scipy.ndimage mode "reflect": d c b a | a b c d | d c b a */
static int reflect(int i, int n) {
  for (;;) {
    if (i < 0) i = -i - 1;
    else if (i >= n) i = 2 * n - i - 1;
    else return i;
  }
}

/* scipy.ndimage.correlate1d with symmetric weights w[0..2r] along rows (axis 0) or columns;
   buf: room for n + 2 r doubles (a line with its reflected ends, as scipy's line buffer) */
static void correlate(const double *in, double *out, int H, int W, int axis, const double *w, int r, double *buf) {
  const double *fw = w + r;
  int n = axis == 0 ? H : W, m = axis == 0 ? W : H;
  int step = axis == 0 ? W : 1, stride = axis == 0 ? 1 : W;
  for (int l = 0; l < m; l++) {
    const double *line = in + l * stride;
    double *o = out + l * stride;
    for (int i = -r; i < n + r; i++) buf[i + r] = line[reflect(i, n) * step];
    const double *x = buf + r;
    for (int i = 0; i < n; i++) {
      double acc = x[i] * fw[0];
      for (int j = -r; j < 0; j++) acc += (x[i + j] + x[i - j]) * fw[j];
      o[i * step] = acc;
    }
  }
}

/* image_analysis._otsu of v[0..n) (hi > lo checked by the caller) */
static double otsu(const double *v, int n, double lo, double hi) {
  enum { NB = 256 };
  double hist[NB] = {0}, centres[NB], hc[NB], w1[NB], w2[NB], m1[NB], m2[NB], a2[NB];
  double scale = NB / (hi - lo), width = (hi - lo) / NB;
  for (int i = 0; i < n; i++) {
    long k = (long)((v[i] - lo) * scale);
    if (k > NB - 1) k = NB - 1;
    hist[k] += 1.0;
  }
  double acc = 0.0, acc2 = 0.0;
  for (int k = 0; k < NB; k++) {
    centres[k] = lo + (k + 0.5) * width;
    hc[k] = hist[k] * centres[k];
    acc += hist[k]; w1[k] = acc;
    acc2 += hc[k]; m1[k] = acc2 / (w1[k] > 1e-300 ? w1[k] : 1e-300);
  }
  acc = 0.0; acc2 = 0.0;
  for (int k = NB - 1; k >= 0; k--) { acc += hist[k]; w2[k] = acc; acc2 += hc[k]; a2[k] = acc2; }
  for (int k = 0; k < NB; k++) m2[k] = a2[k] / (w2[k] > 1e-300 ? w2[k] : 1e-300);
  int best = 0; double vbest = -1.0;
  for (int k = 0; k < NB - 1; k++) {
    double d = m1[k] - m2[k + 1];
    double var = w1[k] * w2[k + 1] * (d * d);
    if (k == 0 || var > vbest) { vbest = var; best = k; }     /* np.argmax: the first largest */
  }
  return centres[best];
}

static int find(int *parent, int i) {
  while (parent[i] != i) { parent[i] = parent[parent[i]]; i = parent[i]; }
  return i;
}

static void unite(int *parent, int a, int b) {      /* the root is the smaller index */
  a = find(parent, a); b = find(parent, b);
  if (a < b) parent[b] = a; else if (b < a) parent[a] = b;
}

/* Halir-Flusser conic of n points (col, row) and the rms Sampson distance, as
   image_analysis.fit_conic_halir_flusser and sampson_rms: 0, or 1 where the Python fit decides
   (too few points, a degenerate or singular scatter, complex or not exactly one elliptical
   eigenvector).  The 3 x 3 eigenproblem: the real roots of the characteristic cubic
   (trigonometric form, two Newton polishes), eigenvectors as the largest cross product of two
   rows of M - lambda I. */
static int fit_conic(const double *pts, int n, double *P, double *res) {
  if (n < 5) return 1;
  double mx = 0.0, my = 0.0;
  for (int i = 0; i < n; i++) { mx += pts[2 * i]; my += pts[2 * i + 1]; }
  mx /= n; my /= n;
  double ss = 0.0;
  for (int i = 0; i < n; i++) { double dx = pts[2 * i] - mx, dy = pts[2 * i + 1] - my; ss += dx * dx + dy * dy; }
  double s = sqrt(0.5 * ss / n);
  if (!(s > 0)) return 1;
  double S[6][6] = {{0}};
  for (int i = 0; i < n; i++) {
    double x = (pts[2 * i] - mx) / s, y = (pts[2 * i + 1] - my) / s;
    double d[6] = {x * x, x * y, y * y, x, y, 1.0};
    for (int a = 0; a < 6; a++) for (int b = a; b < 6; b++) S[a][b] += d[a] * d[b];
  }
  for (int a = 0; a < 6; a++) for (int b = 0; b < a; b++) S[a][b] = S[b][a];
  /* T = -S3^-1 S2' by LU with partial pivoting */
  double L[3][3], T[3][3];
  int piv[3];
  for (int a = 0; a < 3; a++) for (int b = 0; b < 3; b++) L[a][b] = S[3 + a][3 + b];
  for (int k = 0; k < 3; k++) {
    int p = k;
    for (int i = k + 1; i < 3; i++) if (fabs(L[i][k]) > fabs(L[p][k])) p = i;
    piv[k] = p;
    if (p != k) for (int j = 0; j < 3; j++) { double t = L[k][j]; L[k][j] = L[p][j]; L[p][j] = t; }
    if (L[k][k] == 0.0) return 1;
    for (int i = k + 1; i < 3; i++) {
      L[i][k] /= L[k][k];
      for (int j = k + 1; j < 3; j++) L[i][j] -= L[i][k] * L[k][j];
    }
  }
  for (int c = 0; c < 3; c++) {          /* column c of T: S3 t = -S2[c, :] */
    double b[3] = {-S[c][3], -S[c][4], -S[c][5]};
    for (int k = 0; k < 3; k++) if (piv[k] != k) { double t = b[k]; b[k] = b[piv[k]]; b[piv[k]] = t; }
    for (int i = 1; i < 3; i++) for (int j = 0; j < i; j++) b[i] -= L[i][j] * b[j];
    for (int i = 2; i >= 0; i--) { for (int j = i + 1; j < 3; j++) b[i] -= L[i][j] * b[j]; b[i] /= L[i][i]; }
    for (int i = 0; i < 3; i++) T[i][c] = b[i];
  }
  double M0[3][3], M[3][3];
  for (int a = 0; a < 3; a++) for (int b = 0; b < 3; b++) {
    double acc = S[a][b];
    for (int k = 0; k < 3; k++) acc += S[a][3 + k] * T[k][b];
    M0[a][b] = acc;
  }
  for (int b = 0; b < 3; b++) { M[0][b] = M0[2][b] * 0.5; M[1][b] = -M0[1][b]; M[2][b] = M0[0][b] * 0.5; }
  double tr = M[0][0] + M[1][1] + M[2][2];
  double c1 = M[0][0] * M[1][1] - M[0][1] * M[1][0] + M[0][0] * M[2][2] - M[0][2] * M[2][0]
            + M[1][1] * M[2][2] - M[1][2] * M[2][1];
  double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0])
             + M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
  /* lambda^3 - tr lambda^2 + c1 lambda - det = 0; lambda = u + tr / 3, u^3 + p u + q = 0 */
  double p = c1 - tr * tr / 3.0, q = -2.0 * tr * tr * tr / 27.0 + tr * c1 / 3.0 - det;
  if (!(p < 0.0) || 4.0 * p * p * p + 27.0 * q * q > 0.0) return 1;
  double amp = 2.0 * sqrt(-p / 3.0), arg = 1.5 * q / p * sqrt(-3.0 / p);
  if (arg > 1.0) arg = 1.0;
  if (arg < -1.0) arg = -1.0;
  double phi = acos(arg) / 3.0, v[3] = {0.0, 0.0, 0.0};
  int found = 0;
  for (int k = 0; k < 3; k++) {
    double lam = amp * cos(phi - 2.0 * M_PI * k / 3.0) + tr / 3.0;
    for (int it = 0; it < 2; it++) {
      double f = ((lam - tr) * lam + c1) * lam - det, df = (3.0 * lam - 2.0 * tr) * lam + c1;
      if (df != 0.0) lam -= f / df;
    }
    double A[3][3], best = 0.0, e[3] = {0.0, 0.0, 0.0};
    for (int a = 0; a < 3; a++) for (int b = 0; b < 3; b++) A[a][b] = M[a][b] - (a == b ? lam : 0.0);
    for (int i = 0; i < 3; i++) {
      const double *r = A[i], *t = A[(i + 1) % 3];
      double c[3] = {r[1] * t[2] - r[2] * t[1], r[2] * t[0] - r[0] * t[2], r[0] * t[1] - r[1] * t[0]};
      double nn = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
      if (nn > best) { best = nn; e[0] = c[0]; e[1] = c[1]; e[2] = c[2]; }
    }
    if (!(best > 0.0)) return 1;
    if (4.0 * e[0] * e[2] - e[1] * e[1] > 0.0) { found++; v[0] = e[0]; v[1] = e[1]; v[2] = e[2]; }
  }
  if (found != 1) return 1;
  double A = v[0], B = v[1], C = v[2];
  double Dn = T[0][0] * A + T[0][1] * B + T[0][2] * C, En = T[1][0] * A + T[1][1] * B + T[1][2] * C;
  double Fn = T[2][0] * A + T[2][1] * B + T[2][2] * C;
  P[0] = A; P[1] = B; P[2] = C;
  P[3] = -2 * A * mx - B * my + Dn * s;
  P[4] = -B * mx - 2 * C * my + En * s;
  P[5] = A * mx * mx + B * mx * my + C * my * my - Dn * s * mx - En * s * my + Fn * s * s;
  double nrm = 0.0;
  for (int i = 0; i < 6; i++) nrm += P[i] * P[i];
  nrm = sqrt(nrm);
  double sign = P[0] >= 0 ? 1.0 : -1.0;
  for (int i = 0; i < 6; i++) P[i] = sign * P[i] / nrm;
  double acc = 0.0;
  for (int i = 0; i < n; i++) {
    double x = pts[2 * i], y = pts[2 * i + 1];
    double qv = P[0] * x * x + P[1] * x * y + P[2] * y * y + P[3] * x + P[4] * y + P[5];
    double gx = 2 * P[0] * x + P[1] * y + P[3], gy = P[1] * x + 2 * P[2] * y + P[4], g2 = gx * gx + gy * gy;
    acc += qv * qv / (g2 > 1e-300 ? g2 : 1e-300);
  }
  *res = sqrt(acc / n);
  return 0;
}

/* g: H x W window; w: 2r + 1 Gaussian weights; pts: room for 4 H W doubles (col, row pairs);
   out: median, sigma_d, snr, area, level, number of points, the conic (6), its rms Sampson distance,
   1 if the conic was fitted here.  Returns FIT or a status. */
int window_analysis(const double *g, int H, int W, const double *w, int r, double sigma_denoise,
                    double min_snr, double min_area, double edge_level, double *pts, double *out) {
  const int N = H * W, hs = (H + 1) / 2, ws = (W + 1) / 2;
  int code = NO_MEMORY;
  double *sub = malloc(sizeof(double) * hs * ws), *tmp = malloc(sizeof(double) * N);
  double *den = malloc(sizeof(double) * N), *vals = malloc(sizeof(double) * N);
  int *parent = malloc(sizeof(int) * 2 * N), *label = malloc(sizeof(int) * (N + 1));
  int *stack = malloc(sizeof(int) * N);
  int *seg = malloc(sizeof(int) * 4 * N), *edge_seg = malloc(sizeof(int) * 2 * N);
  double *edge_pt = malloc(sizeof(double) * 4 * N);
  unsigned char *mask = malloc(N), *outside = malloc(N);
  int *count = malloc(sizeof(int) * 2 * N);
  if (!sub || !tmp || !den || !vals || !parent || !label || !stack || !seg || !edge_seg || !edge_pt || !mask
      || !outside || !count) goto done;
  for (int i = 0; i < N_OUT_; i++) out[i] = 0.0;

  /* 2. background median and noise */
  int ns = 0;
  for (int i = 0; i < H; i += 2) for (int j = 0; j < W; j += 2) sub[ns++] = g[i * W + j];
  double med = percentile(sub, ns, 50.0);
  double sum = 0.0;
  for (int i = 0; i < H; i += 2) for (int j = 0; j < W - 1; j++) { double d = g[i * W + j + 1] - g[i * W + j]; sum += d * d; }
  double sigma_n = sqrt(0.5 * sum / (hs * (W - 1)));
  /* 3. denoising */
  double *line = malloc(sizeof(double) * ((H > W ? H : W) + 2 * r));
  if (!line) goto done;
  correlate(g, tmp, H, W, 0, w, r, line);
  correlate(tmp, den, H, W, 1, w, r, line);
  free(line);
  double sigma_d = sigma_n / (2 * sqrt(M_PI) * sigma_denoise);
  if (1e-3 > sigma_d) sigma_d = 1e-3;
  out[0] = med; out[1] = sigma_d;
  double floor_ = med + min_snr * sigma_d, dmax = den[0];
  for (int i = 1; i < N; i++) if (den[i] > dmax) dmax = den[i];
  if (!(dmax > floor_)) { out[2] = (dmax - med) / sigma_d; code = NO_OBJECT; goto done; }
  /* 4. threshold */
  ns = 0;
  for (int i = 0; i < H; i += 2) for (int j = 0; j < W; j += 2) sub[ns++] = den[i * W + j];
  double lo = sub[0], hi = sub[0];
  for (int i = 1; i < ns; i++) { if (sub[i] < lo) lo = sub[i]; if (sub[i] > hi) hi = sub[i]; }
  if (!(hi > lo)) { code = NO_OBJECT; goto done; }
  double t = otsu(sub, ns, lo, hi);
  if (floor_ > t) t = floor_;
  /* 5. 8-connected labels in raster order, the largest component */
  for (int i = 0; i < N; i++) { mask[i] = den[i] > t; parent[i] = i; }
  for (int i = 0; i < H; i++) for (int j = 0; j < W; j++) {
    int p = i * W + j;
    if (!mask[p]) continue;
    if (j > 0 && mask[p - 1]) unite(parent, p, p - 1);
    if (i > 0) {
      if (j > 0 && mask[p - W - 1]) unite(parent, p, p - W - 1);
      if (mask[p - W]) unite(parent, p, p - W);
      if (j < W - 1 && mask[p - W + 1]) unite(parent, p, p - W + 1);
    }
  }
  int nlab = 0;
  for (int p = 0; p < N; p++) {
    if (!mask[p]) { label[p] = 0; continue; }
    int root = find(parent, p);
    if (root == p) { label[p] = ++nlab; count[nlab] = 0; }
    else label[p] = label[root];
    count[label[p]]++;
  }
  if (nlab == 0) { code = NO_OBJECT; goto done; }
  int k = 1;
  for (int l = 2; l <= nlab; l++) if (count[l] > count[k]) k = l;
  out[3] = count[k];
  if (count[k] < min_area) { code = TOO_SMALL; goto done; }
  int rmin = H, rmax = -1, cmin = W, cmax = -1;
  for (int i = 0; i < H; i++) for (int j = 0; j < W; j++) if (label[i * W + j] == k) {
    rmin = i < rmin ? i : rmin; rmax = i > rmax ? i : rmax;
    cmin = j < cmin ? j : cmin; cmax = j > cmax ? j : cmax;
  }
  if (rmin == 0 || cmin == 0 || rmax + 1 == H || cmax + 1 == W) { code = EDGE; goto done; }
  /* 4-connected holes filled: flood the complement from the box's border */
  int bh = rmax - rmin + 1, bw = cmax - cmin + 1, top = 0;
  for (int i = 0; i < bh; i++) for (int j = 0; j < bw; j++) {
    int q = i * bw + j;
    mask[q] = label[(i + rmin) * W + j + cmin] == k;
    outside[q] = 0;
  }
  for (int i = 0; i < bh; i++) for (int j = 0; j < bw; j++) {
    int q = i * bw + j;
    if ((i == 0 || j == 0 || i == bh - 1 || j == bw - 1) && !mask[q] && !outside[q]) { outside[q] = 1; stack[top++] = q; }
  }
  while (top > 0) {
    int q = stack[--top], i = q / bw, j = q % bw;
    int nb[4] = {i > 0 ? q - bw : -1, i < bh - 1 ? q + bw : -1, j > 0 ? q - 1 : -1, j < bw - 1 ? q + 1 : -1};
    for (int m = 0; m < 4; m++) if (nb[m] >= 0 && !mask[nb[m]] && !outside[nb[m]]) { outside[nb[m]] = 1; stack[top++] = nb[m]; }
  }
  int nv = 0;
  for (int i = 0; i < bh; i++) for (int j = 0; j < bw; j++) if (!outside[i * bw + j]) vals[nv++] = den[(i + rmin) * W + j + cmin];
  double plateau = percentile(vals, nv, 95.0);
  double snr = (plateau - med) / sigma_d, level = med + edge_level * (plateau - med);
  out[2] = snr; out[3] = nv; out[4] = level;
  /* 6. marching squares on the crop */
  int r0 = rmin - 3 > 0 ? rmin - 3 : 0, r1 = rmax + 4 < H ? rmax + 4 : H;
  int c0 = cmin - 3 > 0 ? cmin - 3 : 0, c1 = cmax + 4 < W ? cmax + 4 : W;
  int h = r1 - r0, wc = c1 - c0, nh = h * (wc - 1), ne = nh + (h - 1) * wc, nseg = 0;
  const double *crop = den + r0 * W + c0;
  for (int i = 0; i < h; i++) for (int j = 0; j < wc; j++) if (crop[i * W + j] == level) { code = TIE; goto done; }
  for (int e = 0; e < ne; e++) edge_seg[e] = -1;
  for (int i = 0; i < h - 1; i++) for (int j = 0; j < wc - 1; j++) {
    double ul = crop[i * W + j], ur = crop[i * W + j + 1], ll = crop[(i + 1) * W + j], lr = crop[(i + 1) * W + j + 1];
    int sq = (ul > level) + 2 * (ur > level) + 4 * (ll > level) + 8 * (lr > level);
    if (sq == 0 || sq == 15) continue;
    int e_top = i * (wc - 1) + j, e_bottom = (i + 1) * (wc - 1) + j, e_left = nh + i * wc + j, e_right = e_left + 1;
    /* crossing points (row, col) as find_contours: r + fraction along a column edge, c + along a row edge */
    edge_pt[2 * e_top] = i;           edge_pt[2 * e_top + 1] = j + (ur == ul ? 0.0 : (level - ul) / (ur - ul));
    edge_pt[2 * e_bottom] = i + 1;    edge_pt[2 * e_bottom + 1] = j + (lr == ll ? 0.0 : (level - ll) / (lr - ll));
    edge_pt[2 * e_left] = i + (ll == ul ? 0.0 : (level - ul) / (ll - ul));   edge_pt[2 * e_left + 1] = j;
    edge_pt[2 * e_right] = i + (lr == ur ? 0.0 : (level - ur) / (lr - ur));  edge_pt[2 * e_right + 1] = j + 1;
    int pair[4], np_ = 1;
    switch (sq) {
      case 1: case 14: pair[0] = e_top; pair[1] = e_left; break;
      case 2: case 13: pair[0] = e_right; pair[1] = e_top; break;
      case 3: case 12: pair[0] = e_right; pair[1] = e_left; break;
      case 4: case 11: pair[0] = e_left; pair[1] = e_bottom; break;
      case 5: case 10: pair[0] = e_top; pair[1] = e_bottom; break;
      case 7: case 8: pair[0] = e_right; pair[1] = e_bottom; break;
      case 6: pair[0] = e_right; pair[1] = e_top; pair[2] = e_left; pair[3] = e_bottom; np_ = 2; break;
      default: /* 9 */ pair[0] = e_top; pair[1] = e_left; pair[2] = e_bottom; pair[3] = e_right; np_ = 2; break;
    }
    for (int m = 0; m < np_; m++) {
      int s = nseg++;
      seg[2 * s] = pair[2 * m]; seg[2 * s + 1] = pair[2 * m + 1]; parent[s] = s;
      for (int side = 0; side < 2; side++) {
        int e = seg[2 * s + side];
        if (edge_seg[e] < 0) edge_seg[e] = s; else unite(parent, s, edge_seg[e]);
      }
    }
  }
  if (nseg == 0) { code = NO_CONTOUR; goto done; }
  for (int s = 0; s < nseg; s++) count[s] = 0;
  for (int s = 0; s < nseg; s++) count[find(parent, s)]++;
  int best = 0;
  for (int s = 1; s < nseg; s++) if (count[s] > count[best]) best = s;    /* roots are first segments */
  int npts = 0;
  double rmin_p = INFINITY, rmax_p = -INFINITY, cmin_p = INFINITY, cmax_p = -INFINITY;
  for (int s = 0; s < nseg; s++) {
    if (find(parent, s) != best) continue;
    for (int side = 0; side < 2; side++) {
      int e = seg[2 * s + side];
      if (edge_seg[e] == -2) continue;
      edge_seg[e] = -2;
      double row = edge_pt[2 * e] + r0, col = edge_pt[2 * e + 1] + c0;
      pts[2 * npts] = col; pts[2 * npts + 1] = row; npts++;
      rmin_p = row < rmin_p ? row : rmin_p; rmax_p = row > rmax_p ? row : rmax_p;
      cmin_p = col < cmin_p ? col : cmin_p; cmax_p = col > cmax_p ? col : cmax_p;
    }
  }
  out[5] = npts;
  code = (rmin_p <= 0 || cmin_p <= 0 || rmax_p >= H - 1 || cmax_p >= W - 1) ? EDGE : FIT;
  if (code == FIT) out[13] = fit_conic(pts, npts, out + 6, out + 12) == 0;
done:
  free(sub); free(tmp); free(den); free(vals); free(parent); free(label); free(stack); free(seg); free(edge_seg);
  free(edge_pt); free(mask); free(outside); free(count);
  return code;
}
""".replace("N_OUT_", str(N_OUT))


@lru_cache(maxsize=1)
def library():
    """The compiled window stages (ctypes function), or None (logged) when no C compiler works."""
    try:
        path, _ = shared_library(SOURCE, "camera", FLAGS)
        fn = ctypes.CDLL(str(path)).window_analysis
    except (OSError, subprocess.SubprocessError) as exc:
        detail = getattr(exc, "stderr", None) or exc
        log.warning("no compiled window analysis (%s); the Python path is used", str(detail).strip()[:300])
        return None
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_void_p, ctypes.c_int, ctypes.c_double,
                   ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.c_void_p, ctypes.c_void_p]
    fn.restype = ctypes.c_int
    return fn


def window_stages(fn, g: np.ndarray, weights: np.ndarray, sigma_denoise: float, min_snr: float, min_area: float,
                  edge_level: float):
    """Run the compiled stages on g (2-D float64): (code, out, points, conic), points an (n, 2)
    array of (col, row) when code is FIT, conic = (P, rms Sampson distance) when the C fit
    decided, else None (module docstring)."""
    g = np.ascontiguousarray(g, dtype=float)
    H, W = g.shape
    pts = np.empty(4 * H * W)
    out = np.empty(N_OUT)
    code = fn(g.ctypes.data, H, W, weights.ctypes.data, (weights.size - 1) // 2, sigma_denoise, min_snr,
              float(min_area), edge_level, pts.ctypes.data, out.ctypes.data)
    if code > TIE:
        raise MemoryError("the compiled window analysis could not allocate its buffers")
    if code != FIT:
        return code, out, None, None
    return code, out, pts[:2 * int(out[5])].reshape(-1, 2), (out[6:12], float(out[12])) if out[13] else None

"""The RODAS4 step of cosim.masters.rodas compiled to C with the block's F, dF/dX and dF/dt.

CasADi generates C for the compiled block's three functions of (t, X, P) (``CodeGenerator``);
a fixed C kernel beside them does one whole controlled step: J = dF/dX and F_t = dF/dt at
(t0, y0) with their sparsity (F_t left out where it is structurally zero), the LU of
W = I / (gamma h) - J in J's block triangular form (``block_triangular``: Dulmage-Mendelsohn by
CasADi's ``Sparsity.btf``, a dense LU with partial pivoting inside each diagonal block, the
solve block by block; the main job's 45 states give 32 blocks, the largest 10 x 10, where the
dense LU of all of W took ~30,000 multiply-adds; a dense J gives one block), the six stages
and their solves, the error norm
err = RMS(K_6 / (atol + rtol max(|y0|, |y1|))) and the step-size control with rejections, then
F(t1, y1), the slope at the end for the Hermite dense output.  Coefficients, norm and control
are those of ``rodas`` (passed in from there, not retyped), so the compiled step is the Python
step to round-off (pivoting and summation order differ from LAPACK's and numpy's).

The step loop runs in C too (``rodas_run``, ``CompiledRodas.run``): one call steps from t to the
solver's bound (the next event of the master) and returns there, or at the first step whose end
shows an indicator sign change (the rule of ``hybrid.sign_changed``), with that step's Hermite
data, so the master locates the root on the interpolant by Brent's method as after a single
step; a step-count bound and the ``t + h == t`` guard are inside.  The indicators are evaluated
after every accepted step: compiled with the block (Z(t, X, P) from the components'
``casadi_indicators``) or, where a component gives none, by a call back into Python
(``ctypes``).  With the block's G (outputs and inputs) and F also in the library
(``block_outputs``, ``block_rhs``, and ``block_indicators`` with Z), loading the block, the
indicators' inputs and the compiled indicators (Brent's iterations) cost one C call each instead
of CasADi's virtual machine.  Measured on the main job (13 s, ideal camera, issue 14
tenth session, scenarios/results/bench/i14_s10a, interleaved at load 7-10): simulation CPU 0.79x
the ninth session's, the framework's CPU per event 0.66x, every recorded array bit-identical; the
per-step Python overhead the loop removes was small next to the C step itself.  Warm, one step
of the main job's block costs ~12 us inside C: six F ~5.2 us (CasADi's generated code), J ~2.1,
W and its block LU ~0.5, six solves ~2.5, stage sums, norm and control ~1.9
(scenarios/results/bench/i14_s14b; ~45 us with the dense J and LU and the components' series
written term by term, i14_s12a).

The library is built with the system C compiler (``CC``, default ``cc``) once per block
signature: the SHA-256 of the generated source and the compiler command names a file in
``COSIM_CACHE_DIR`` (default the user's cache directory, ``platformdirs``), never in a run's
output folder.  A cache hit costs a ``dlopen``; a miss pays gcc's compile time (measured in
scenarios/results/bench/i14_s9a).  When no compiler works, ``kernel_for`` returns None and the
master falls back to the Python step.
"""
from __future__ import annotations

import ctypes
import hashlib
import logging
import os
import shlex
import subprocess
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np
import platformdirs

from . import rodas
from .compiled_events import EV_HEADER, EV_NFEV, EV_NJEV, EV_RESTARTS, EVENTS_C
from .rodas import HermiteDense, Rodas

log = logging.getLogger(__name__)
FLAGS = ["-O1", "-shared", "-fPIC"]   # -O2: the same step cost, 1.4x the compile time (i14_s9a)

_KERNEL = r"""
/* RODAS4 step (cosim.masters.compiled_rodas) */
#include <math.h>
#define N %(n)d
static const double ALPHA[6] = {%(alpha)s};
static const double GAMMA_I[6] = {%(gamma_i)s};
static const double A[6][6] = {%(a)s};
static const double C[6][6] = {%(c)s};
static const double M[6] = {%(m)s};
static const double GAMMA = %(gamma)r, SAFETY = %(safety)r, MIN_FACTOR = %(min_factor)r, MAX_FACTOR = %(max_factor)r;
static const double EXPONENT = %(exponent)r;
static casadi_real w_[%(sz_w)d];
static casadi_int iw_[%(sz_iw)d];
static const casadi_real *arg_[%(sz_arg)d];
static casadi_real *res_[%(sz_res)d];
static double ft_[N], K_[6][N], ys_[N], rhs_[N];
/* W = I / (gamma h) - J in block triangular form (module docstring): A = W[RP, CP], diagonal
   blocks dense (column-major, BLK_W[k] into WB_), the entries outside them by row (OFF_*) */
#define NNZ_J %(nnz_j)d
#define NNZ_FT %(nnz_ft)d
#define NB %(nb)d
#define NWB %(nwb)d
#define NOFF %(noff)d
#define UPPER %(upper)d
static const int RP[N] = {%(rp)s}, CP[N] = {%(cp)s};
static const int BLK[NB + 1] = {%(blk)s}, BLK_W[NB] = {%(blk_w)s};
static const int WB_DEST[%(nwbe)d] = {%(wb_dest)s}, WB_J[%(nwbe)d] = {%(wb_j)s}, WB_DIAG[%(nwbe)d] = {%(wb_diag)s};
static const int OFF_PTR[N + 1] = {%(off_ptr)s};
#if NOFF > 0
static const int OFF_COL[NOFF] = {%(off_col)s}, OFF_J[NOFF] = {%(off_j)s}, OFF_DIAG[NOFF] = {%(off_diag)s};
static double OFFV_[NOFF];
#endif
#if NNZ_FT > 0
static const int FT_ROW[NNZ_FT] = {%(ft_row)s};
static double ftnz_[NNZ_FT];
#endif
static double J_[NNZ_J > 0 ? NNZ_J : 1], WB_[NWB], c_[N];
static int piv_[N];

static int rodas_eval(int (*f)(const casadi_real**, casadi_real**, casadi_int*, casadi_real*, int),
                double t, const double *x, const double *p, double *out) {
  arg_[0] = &t; arg_[1] = x; arg_[2] = p; res_[0] = out;
  return f(arg_, res_, iw_, w_, 0);
}

/* the blocks and the outside entries of A from J's nonzeros and 1 / (gamma h) on W's diagonal */
static void rodas_assemble(double d) {
  for (int k = 0; k < NWB; k++) WB_[k] = 0.0;
  for (int e = 0; e < %(nwbe)d; e++) WB_[WB_DEST[e]] = (WB_J[e] >= 0 ? -J_[WB_J[e]] : 0.0) + (WB_DIAG[e] ? d : 0.0);
#if NOFF > 0
  for (int e = 0; e < NOFF; e++) OFFV_[e] = (OFF_J[e] >= 0 ? -J_[OFF_J[e]] : 0.0) + (OFF_DIAG[e] ? d : 0.0);
#endif
}

/* LU with partial pivoting in place of each diagonal block (column-major, size m), as LAPACK's dgetf2 */
static void rodas_lu(void) {
  for (int b = 0; b < NB; b++) {
    const int m = BLK[b + 1] - BLK[b];
    double *W = WB_ + BLK_W[b];
    int *piv = piv_ + BLK[b];
    if (m == 1) { piv[0] = 0; continue; }
    for (int k = 0; k < m; k++) {
      int p = k; double big = fabs(W[k + m * k]);
      for (int i = k + 1; i < m; i++) if (fabs(W[i + m * k]) > big) { big = fabs(W[i + m * k]); p = i; }
      piv[k] = p;
      if (p != k) for (int j = 0; j < m; j++) { double s = W[k + m * j]; W[k + m * j] = W[p + m * j]; W[p + m * j] = s; }
      double d = W[k + m * k];
      if (d == 0.0) continue;
      for (int i = k + 1; i < m; i++) W[i + m * k] /= d;
      for (int j = k + 1; j < m; j++) {
        double wkj = W[k + m * j];
        if (wkj != 0.0) for (int i = k + 1; i < m; i++) W[i + m * j] -= W[i + m * k] * wkj;
      }
    }
  }
}

/* W x = b in place: A y = b[RP] block by block (the blocks after this one first when A is block
   upper triangular), x[CP] = y */
static void rodas_solve(double *b) {
  for (int i = 0; i < N; i++) c_[i] = b[RP[i]];
  for (int bb = 0; bb < NB; bb++) {
    const int blk = UPPER ? NB - 1 - bb : bb, r0 = BLK[blk], m = BLK[blk + 1] - r0;
    const double *W = WB_ + BLK_W[blk];
    const int *piv = piv_ + r0;
    double *x = c_ + r0;
#if NOFF > 0
    for (int i = r0; i < r0 + m; i++) {
      double acc = c_[i];
      for (int e = OFF_PTR[i]; e < OFF_PTR[i + 1]; e++) acc -= OFFV_[e] * c_[OFF_COL[e]];
      c_[i] = acc;
    }
#endif
    if (m == 1) { x[0] /= W[0]; continue; }
    for (int k = 0; k < m; k++) if (piv[k] != k) { double s = x[k]; x[k] = x[piv[k]]; x[piv[k]] = s; }
    for (int j = 0; j < m; j++) { double xj = x[j]; if (xj != 0.0) for (int i = j + 1; i < m; i++) x[i] -= W[i + m * j] * xj; }
    for (int j = m - 1; j >= 0; j--) { x[j] /= W[j + m * j]; double xj = x[j]; for (int i = 0; i < j; i++) x[i] -= W[i + m * j] * xj; }
  }
  for (int j = 0; j < N; j++) b[CP[j]] = c_[j];
}

/* io in: t, t_bound, h_abs, previous step rejected, rtol; out: io[5] h taken, io[6] next h_abs,
   io[7] rejected here, io[8] F evaluations, io[9] Jacobians.  Returns 0, 1 (no advance), 2 (evaluation failed). */
CASADI_SYMBOL_EXPORT int rodas_step(const double *p, const double *y, const double *f0, const double *atol,
                                    double *y_new, double *f_new, double *io) {
  double t = io[0], t_bound = io[1], h_abs = io[2], rtol = io[4], h = 0.0, factor = 1.0;
  int rejected_here = 0, nfev = 0;
  if (rodas_eval(%(jac)s, t, y, p, J_)) return 2;
#if NNZ_FT > 0
  if (rodas_eval(%(ft)s, t, y, p, ftnz_)) return 2;
  for (int i = 0; i < N; i++) ft_[i] = 0.0;
  for (int e = 0; e < NNZ_FT; e++) ft_[FT_ROW[e]] = ftnz_[e];
#endif
  io[9] = 1.0;
  for (;;) {
    h = h_abs < t_bound - t ? h_abs : t_bound - t;
    if (!(t + h > t)) { io[8] = nfev; return 1; }
    rodas_assemble(1.0 / (GAMMA * h));
    rodas_lu();   /* a zero pivot gives inf/nan stages: err is nan, the step shrinks as in Python */
    for (int i = 0; i < N; i++) K_[0][i] = f0[i] + (NNZ_FT > 0 ? (GAMMA_I[0] * h) * ft_[i] : 0.0);
    rodas_solve(K_[0]);
    for (int s = 1; s < 6; s++) {
      for (int i = 0; i < N; i++) { double acc = 0.0; for (int j = 0; j < s; j++) acc += A[s][j] * K_[j][i]; ys_[i] = y[i] + acc; }
      if (rodas_eval(%(rhs)s, t + ALPHA[s] * h, ys_, p, rhs_)) return 2;
      nfev++;
      for (int i = 0; i < N; i++) {
        double acc = 0.0; for (int j = 0; j < s; j++) acc += C[s][j] * K_[j][i];
        double r = rhs_[i] + acc / h;
        if (NNZ_FT > 0 && GAMMA_I[s] != 0.0) r += (GAMMA_I[s] * h) * ft_[i];
        K_[s][i] = r;
      }
      rodas_solve(K_[s]);
    }
    double sum = 0.0;
    for (int i = 0; i < N; i++) {
      double acc = 0.0; for (int j = 0; j < 6; j++) acc += M[j] * K_[j][i];
      y_new[i] = y[i] + acc;
      double e = K_[5][i] / (atol[i] + rtol * fmax(fabs(y[i]), fabs(y_new[i])));
      sum += e * e;
    }
    double err = sqrt(sum / N);
    if (1e-10 > err) err = 1e-10;
    double x = SAFETY * pow(err, EXPONENT);
    factor = MIN_FACTOR > x ? MIN_FACTOR : x;     /* max(MIN, x) as Python's max: nan -> MIN */
    if (!(factor < MAX_FACTOR)) factor = MAX_FACTOR;
    if (err <= 1.0) break;
    h_abs = h * factor;
    rejected_here = 1;
  }
  if ((rejected_here || io[3] != 0.0) && factor > 1.0) factor = 1.0;
  if (rodas_eval(%(rhs)s, t + h, y_new, p, f_new)) return 2;
  io[5] = h; io[6] = h * factor; io[7] = rejected_here; io[8] = nfev + 1;
  return 0;
}
%(outputs)s"""

_OUTPUTS = r"""
/* every block output Y and input U at (t, X) with the outside vector P (the block's G) */
CASADI_SYMBOL_EXPORT int block_outputs(const double *t, const double *x, const double *p, double *Y, double *U) {
  arg_[0] = t; arg_[1] = x; arg_[2] = p; res_[0] = Y; res_[1] = U;
  return %(g)s(arg_, res_, iw_, w_, 0);
}

/* dX/dt = F(t, X, P) */
CASADI_SYMBOL_EXPORT int block_rhs(const double *t, const double *x, const double *p, double *out) {
  arg_[0] = t; arg_[1] = x; arg_[2] = p; res_[0] = out;
  return %(f)s(arg_, res_, iw_, w_, 0);
}

#define NZC %(nz)d
#if NZC > 0
/* the block's indicators Z(t, X, P) */
CASADI_SYMBOL_EXPORT int block_indicators(const double *t, const double *x, const double *p, double *z) {
  arg_[0] = t; arg_[1] = x; arg_[2] = p; res_[0] = z;
  return %(z)s(arg_, res_, iw_, w_, 0);
}
#endif
/* Some indicator nonzero in za has another sign in zb (hybrid.sign_changed, NaN included). */
static int rodas_sign_changed(const double *za, const double *zb, int nz) {
  for (int i = 0; i < nz; i++) {
    double a = za[i], b = zb[i];
    if (a != 0.0 && (a != a || (a > 0.0 ? !(b > 0.0) : !(b < 0.0)))) return 1;
  }
  return 0;
}

/* Steps from (t, y, f) = (io[0], y, f) towards t_bound = io[1] until t_bound, the first sign change
   of the io[15] indicators between two step ends (z in: at t; z_old out: at the last step's
   start) or io[10] steps.  The indicators are the compiled Z(t, X, P) or, without it, zfun(t),
   which writes them into z from the step end left in y (returning nonzero on failure).  y, f, z are left at the last step's end, y_old, f_old, z_old at its
   start (the Hermite data); io[0] t, io[2] the next h_abs (kept at the size wanted before a step
   cut short by the bound), io[3] that step's rejection, io[11] the last step's start, io[12]
   steps, io[13] F evaluations, io[14] Jacobians.  Returns 0 (t_bound), 3 (sign change), 4 (step
   bound), or rodas_step's 1 / 2. */
CASADI_SYMBOL_EXPORT int rodas_run(const double *p, double *y, double *f, const double *atol, double *y_old,
                                   double *f_old, double *z, double *z_old, double *io, int (*zfun)(double)) {
  const double t_bound = io[1];
  const int nz = (int)io[15];
  int steps = 0, code = 0;
  double nfev = 0.0, njev = 0.0;
  io[11] = io[0];
  for (;;) {
    if (!(io[0] < t_bound)) { code = 0; break; }
    if (steps >= (int)io[10]) { code = 4; break; }
    for (int i = 0; i < N; i++) { y_old[i] = y[i]; f_old[i] = f[i]; }
    for (int i = 0; i < nz; i++) z_old[i] = z[i];
    double t_old = io[0], wanted = io[2];
    code = rodas_step(p, y_old, f_old, atol, y, f, io);
    nfev += io[8]; njev += io[9];
    if (code) {       /* y, f as at the start of the failed step */
      for (int i = 0; i < N; i++) { y[i] = y_old[i]; f[i] = f_old[i]; }
      break;
    }
    steps++;
    double t_new = t_old + io[5], h_next = io[6];
    if (t_new == t_bound && t_new - t_old < wanted && h_next < wanted) h_next = wanted;
    io[0] = t_new; io[2] = h_next; io[3] = io[7]; io[11] = t_old;
    if (nz == 0) continue;
#if NZC > 0
    if (rodas_eval(%(z)s, t_new, y, p, z)) { code = 2; break; }
#else
    if (zfun == 0 || zfun(t_new)) { code = 2; break; }
#endif
    if (rodas_sign_changed(z_old, z, nz)) { code = 3; break; }
  }
  io[12] = steps; io[13] = nfev; io[14] = njev;
  return code;
}
%(events)s"""


def _numbers(values) -> str:
    return ", ".join(repr(float(v)) for v in np.ravel(values))


def _ints(values) -> str:
    return ", ".join(str(int(v)) for v in values) or "0"


def block_triangular(J: ca.Sparsity) -> dict:
    """The structure of W = I / (gamma h) - J that the kernel factors: W's pattern (J's and the
    diagonal) permuted to block triangular form A = W[RP, CP] (Dulmage-Mendelsohn, CasADi's
    ``Sparsity.btf``, from CSparse's cs_dmperm), each diagonal block stored dense (its LU with
    partial pivoting inside the block), the entries outside the blocks by row.  For every W
    nonzero: where it goes, the index of its J nonzero (-1: not in J) and whether it is on W's
    diagonal.  A dense J gives one block: the dense LU of the whole W."""
    n = J.size1()
    W = J + ca.Sparsity.diag(n)
    nb, rp, cp, rblk, cblk, _cr, _cc = W.btf()
    assert list(rblk) == list(cblk), "W has a zero-free diagonal: square diagonal blocks"
    rpos, cpos = np.empty(n, int), np.empty(n, int)
    rpos[np.asarray(rp)], cpos[np.asarray(cp)] = np.arange(n), np.arange(n)
    block_of = np.repeat(np.arange(nb), np.diff(rblk))
    blk_w = np.r_[0, np.cumsum(np.diff(rblk) ** 2)]
    j_index = {rc: k for k, rc in enumerate(zip(J.get_triplet()[0], J.get_triplet()[1]))}
    wb, off = [], [[] for _ in range(n)]
    later = earlier = False
    for r, c in zip(*W.get_triplet()):
        i, j = rpos[r], cpos[c]
        jk, diag = j_index.get((r, c), -1), int(r == c)
        b, bj = block_of[i], block_of[j]
        if b == bj:
            r0, m = rblk[b], rblk[b + 1] - rblk[b]
            wb.append((blk_w[b] + (i - r0) + m * (j - r0), jk, diag))
        else:
            later, earlier = later or bj > b, earlier or bj < b
            off[i].append((j, jk, diag))
    assert not (later and earlier), "a block triangular form is upper or lower"
    ptr = np.r_[0, np.cumsum([len(o) for o in off])]
    flat = [e for o in off for e in o]
    return {"nb": nb, "rp": list(rp), "cp": list(cp), "blk": list(rblk), "blk_w": list(blk_w[:-1]),
            "nwb": int(blk_w[-1]), "wb": wb, "off_ptr": list(ptr), "off": flat, "upper": int(not earlier)}


def source(F: ca.Function, J: ca.Function, Ft: ca.Function, G: ca.Function | None = None,
           Z: ca.Function | None = None) -> str:
    """C of F, J, F_t (CasADi) and the RODAS4 kernel for a block of F's size; with G (the block's
    outputs and inputs) also ``block_outputs``, ``block_rhs`` and the step loop ``rodas_run``
    (Z: the block's indicators, none when absent).  J and F_t are read with their sparsity (a
    dense one works too): the kernel factors W in J's block triangular form
    (``block_triangular``) and leaves out F_t when it is structurally zero."""
    n = F.sparsity_in(1).numel()
    cg = ca.CodeGenerator("rodas_block", {"with_header": False, "casadi_real": "double"})
    funs = tuple(f for f in (F, J, Ft, G, Z) if f is not None)
    for f in funs:
        cg.add(f)
    nz = 0 if Z is None else Z.sparsity_out(0).numel()
    bt = block_triangular(J.sparsity_out(0))
    ft_sp = Ft.sparsity_out(0)
    kernel = _KERNEL % {
        "outputs": "" if G is None else _OUTPUTS % {
            "g": G.name(), "f": F.name(), "nz": nz, "z": "" if Z is None else Z.name(),
            "events": EVENTS_C % {"rhs": F.name(), "z": "" if Z is None else Z.name(), "header": EV_HEADER}},
        "n": n, "alpha": _numbers(rodas.ALPHA), "gamma_i": _numbers(rodas.GAMMA_I), "a": _numbers(rodas.A),
        "c": _numbers(rodas.C), "m": _numbers(rodas.M), "gamma": rodas.GAMMA, "safety": rodas.SAFETY,
        "min_factor": rodas.MIN_FACTOR, "max_factor": rodas.MAX_FACTOR, "exponent": -1.0 / rodas.ORDER_ESTIMATE,
        "sz_w": max(max(f.sz_w() for f in funs), 1), "sz_iw": max(max(f.sz_iw() for f in funs), 1),
        "sz_arg": max(f.sz_arg() for f in funs), "sz_res": max(f.sz_res() for f in funs),
        "rhs": F.name(), "jac": J.name(), "ft": Ft.name(),
        "nnz_j": J.sparsity_out(0).nnz(), "nnz_ft": ft_sp.nnz(), "ft_row": _ints(ft_sp.get_triplet()[0]),
        "nb": bt["nb"], "nwb": bt["nwb"], "noff": len(bt["off"]), "upper": bt["upper"],
        "rp": _ints(bt["rp"]), "cp": _ints(bt["cp"]), "blk": _ints(bt["blk"]), "blk_w": _ints(bt["blk_w"]),
        "nwbe": len(bt["wb"]), "wb_dest": _ints(e[0] for e in bt["wb"]), "wb_j": _ints(e[1] for e in bt["wb"]),
        "wb_diag": _ints(e[2] for e in bt["wb"]), "off_ptr": _ints(bt["off_ptr"]),
        "off_col": _ints(e[0] for e in bt["off"]), "off_j": _ints(e[1] for e in bt["off"]),
        "off_diag": _ints(e[2] for e in bt["off"])}
    return cg.dump() + kernel


def cache_dir(kind: str = "rodas") -> Path:
    return Path(os.environ.get("COSIM_CACHE_DIR") or platformdirs.user_cache_dir("cosim")) / kind


def shared_library(src: str, kind: str, flags=FLAGS) -> tuple[Path, float]:
    """The shared library of the C source ``src`` built with the system C compiler (``CC``,
    default ``cc``) and ``flags``, cached under ``cache_dir(kind)`` by the SHA-256 of the source
    and the command: (its path, the compile time in s, 0 on a hit).  Raises OSError or
    subprocess.SubprocessError when the compiler is missing or fails."""
    cc = shlex.split(os.environ.get("CC", "cc"))
    key = hashlib.sha256((src + "\0" + " ".join(cc + list(flags))).encode()).hexdigest()[:24]
    folder = cache_dir(kind)
    path = folder / f"{kind}_{key}.so"
    if path.exists():
        return path, 0.0
    folder.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(dir=folder) as tmp:
        c_file, so = Path(tmp) / f"{kind}.c", Path(tmp) / f"{kind}.so"
        c_file.write_text(src)
        subprocess.run(cc + list(flags) + ["-o", str(so), str(c_file), "-lm"], check=True, capture_output=True,
                       text=True, timeout=600)
        os.replace(so, path)     # atomic: a parallel process sees no half-written library
    compile_s = time.perf_counter() - t0
    log.info("compiled %s in %.2f s", path.name, compile_s)
    return path, compile_s


class Kernel:
    """The compiled step of one block: ``step`` over numpy buffers (module docstring)."""

    def __init__(self, path: Path, n: int, compile_s: float, outputs: bool = False):
        self.lib = ctypes.CDLL(str(path))
        self.fn = self.lib.rodas_step
        self.fn.argtypes = [ctypes.c_void_p] * 7
        self.fn.restype = ctypes.c_int
        # block_outputs(t, X, P, Y, U), block_rhs(t, X, P, F) and rodas_run when built with G
        self.outputs = self.rhs = self.run = self.events = self.indicators = None
        if outputs:
            self.outputs, self.rhs, self.run = self.lib.block_outputs, self.lib.block_rhs, self.lib.rodas_run
            self.events = self.lib.rodas_events      # the master's block events (cosim.masters.compiled_events)
            self.outputs.argtypes, self.rhs.argtypes = [ctypes.c_void_p] * 5, [ctypes.c_void_p] * 4
            self.run.argtypes, self.events.argtypes = [ctypes.c_void_p] * 10, [ctypes.c_void_p] * 13
            self.outputs.restype = self.rhs.restype = self.run.restype = self.events.restype = ctypes.c_int
            if hasattr(self.lib, "block_indicators"):     # built with the compiled Z
                self.indicators = self.lib.block_indicators
                self.indicators.argtypes, self.indicators.restype = [ctypes.c_void_p] * 4, ctypes.c_int
        self.n, self.path, self.compile_s = n, path, compile_s


def kernel_for(F: ca.Function, J: ca.Function, Ft: ca.Function, G: ca.Function | None = None,
               Z: ca.Function | None = None) -> Kernel | None:
    """The compiled RODAS4 step for these block functions (and G's ``block_outputs``), from the
    cache or built now; None (logged) when CasADi cannot generate C for them or the C compiler
    is missing or fails."""
    try:
        src = source(F, J, Ft, G, Z)
    except RuntimeError as exc:      # a function CasADi's code generator does not support
        log.warning("no compiled RODAS4 step (code generation: %s); the Python step is used", str(exc)[:300])
        return None
    try:
        path, compile_s = shared_library(src, "rodas")
        return Kernel(path, F.sparsity_in(1).numel(), compile_s, outputs=G is not None)
    except (OSError, subprocess.SubprocessError) as exc:
        detail = getattr(exc, "stderr", None) or exc
        log.warning("no compiled RODAS4 step (%s); the Python step is used", str(detail).strip()[:300])
        return None


class CompiledRodas(Rodas):
    """``Rodas`` whose step is the compiled kernel; ``p`` is the block's outside vector P (read
    at every step: the master sets it at loads), ``counter`` gets nfev / njev (the block)."""

    def __init__(self, kernel: Kernel, fun, t0, y0, t_bound, p: np.ndarray, counter=None, rtol=1e-3, atol=1e-6,
                 first_step=None, nz: int = 0, indicators=None):
        n = len(y0)
        self._atol, self._io = np.zeros(n), np.zeros(16)
        super().__init__(fun, t0, y0, t_bound, jac=None, rtol=rtol, atol=atol, first_step=first_step)
        self._y, self._f0 = np.zeros(n), np.zeros(n)
        self._y_new, self._f_new = np.zeros(n), np.zeros(n)
        self._p = p
        self._args = [a.ctypes.data for a in (p, self._y, self._f0, self._atol, self._y_new, self._f_new, self._io)]
        self._fn, self._counter = kernel.fn, counter
        self._run, self._events = kernel.run, kernel.events
        if self._run is not None:
            self._ry, self._rf, self._ry_old, self._rf_old = (np.zeros(n) for _ in range(4))
            self.z, self.z_old = np.zeros(nz), np.zeros(nz)
            self._io[15] = nz
            self._zfun = self._callback(indicators) if indicators is not None else None
            self._run_args = [a.ctypes.data for a in (p, self._ry, self._rf, self._atol, self._ry_old, self._rf_old,
                                                      self.z, self.z_old, self._io)] + [self._zfun]

    def _callback(self, indicators):
        """zfun for ``rodas_run``: the indicators ``indicators(t, y)`` (Python) at a step end into
        ``z``.  An exception is kept and raised again after the C call (ctypes cannot pass it)."""
        self._error = None

        def zfun(t):
            try:
                self.z[:] = indicators(t, self._ry)
                return 0
            except Exception as exc:       # noqa: BLE001 - re-raised by ``run``
                self._error = exc
                return 1
        return ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_double)(zfun)

    def run(self, z: np.ndarray, max_steps: int) -> tuple[int, bool]:
        """Steps towards ``t_bound`` in one C call (``rodas_run``) until it, the first sign change of
        the compiled indicators (``z``: their values at the start) or ``max_steps`` steps.  Leaves the
        solver at the last step's end with its Hermite interpolant, ``z`` / ``z_old`` the indicators
        at the last step's end / start; returns the number of steps and whether an indicator
        changed sign over the last one.  Raises RuntimeError on a step
        that does not advance time or a failed evaluation (the messages of ``step``)."""
        io = self._io
        self._ry[:] = self.y
        self._rf[:] = self.f
        self.z[:] = z
        io[0], io[1], io[2], io[3], io[10] = self.t, self.t_bound, self.h_abs, self._rejected, max_steps
        code = self._run(*self._run_args)
        if self._zfun is not None and self._error is not None:
            error, self._error = self._error, None
            raise error
        steps = int(io[12])
        if self._counter is not None:
            self._counter.nfev += int(io[13])
            self._counter.njev += int(io[14])
        if steps:
            self.t_old, self.t, self.h_abs, self._rejected = io[11], io[0], io[2], bool(io[3])
            self.y, self.f = self._ry.copy(), self._rf.copy()
            self._sol = None       # the last step's interpolant, made when asked (``_dense_output_impl``)
            if not self.t < self.t_bound:
                self.status = "finished"
        if code in (1, 2):
            raise RuntimeError("step size does not advance time" if code == 1 else
                               "the compiled block failed to evaluate")
        return steps, code == 3

    def run_events(self, ev: np.ndarray, scale: np.ndarray, rows: np.ndarray, z: np.ndarray,
                   X: np.ndarray | None = None, reads: np.ndarray | None = None) -> int:
        """The master's steps with block events only, in one C call (``rodas_events``, module
        docstring of cosim.masters.compiled_events): from the solver's last step end, or restarted
        from ``X`` at the master time ``ev[0]`` when given; ``z`` the indicators there.  Leaves the
        solver at the last step's end (its interpolant made when asked), the tolerances it
        restarted with in ``atol``, ``scale`` updated; returns the C code."""
        io = self._io
        if X is None:
            self._ry[:] = self.y
            self._rf[:] = self.f
            io[0], io[1], io[2], io[3] = self.t, self.t_bound, self.h_abs, self._rejected
        else:
            self._ry[:] = X
        self.z[:] = z
        code = self._events(*self._run_args[:-1], ev.ctypes.data, scale.ctypes.data, rows.ctypes.data,
                            None if reads is None else reads.ctypes.data)
        if self._counter is not None:
            self._counter.nfev += int(ev[EV_NFEV])
            self._counter.njev += int(ev[EV_NJEV])
        self.t_old, self.t, self.t_bound, self.h_abs, self._rejected = io[11], io[0], io[1], io[2], bool(io[3])
        self.y, self.f = self._ry.copy(), self._rf.copy()
        if ev[EV_RESTARTS]:
            self.atol = self._atol.copy()
        self._sol = None
        self.status = "running" if self.t < self.t_bound else "finished"
        return code

    def _dense_output_impl(self):
        """The last step's Hermite interpolant; after ``run``, from its buffers (which only the
        next ``run`` overwrites), made on the first call: the master asks for it only to locate
        a state event."""
        if self._sol is None:
            self._sol = HermiteDense(self.t_old, self.t, self._ry_old.copy(), self.y, self._rf_old.copy(), self.f)
        return self._sol

    def _begin(self, rtol, atol, first_step) -> None:
        super()._begin(rtol, atol, first_step)
        self._atol[:] = self.atol      # the kernel reads the buffers (their addresses are bound once)
        self._io[4] = self.rtol

    def _step_impl(self):
        io = self._io
        self._y[:] = self.y
        self._f0[:] = self.f
        io[0], io[1], io[2], io[3] = self.t, self.t_bound, self.h_abs, self._rejected
        code = self._fn(*self._args)
        if self._counter is not None:
            self._counter.nfev += int(io[8])
            self._counter.njev += int(io[9])
        if code == 1:
            return False, "step size does not advance time"
        if code:
            return False, "the compiled block failed to evaluate"
        t, y_new, f_new = self.t, self._y_new.copy(), self._f_new.copy()
        t_new = t + io[5]
        self._rejected = bool(io[7])
        self._sol = HermiteDense(t, t_new, self.y, y_new, self.f, f_new)
        self.t_old, self.t, self.y, self.f = t, t_new, y_new, f_new
        self.h_abs = io[6]
        return True, None

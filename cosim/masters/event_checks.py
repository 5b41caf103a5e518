"""The per-event checks of every master in one compiled call: the finite check of every output
(``System.check_finite``) and the oscillation watch of the coupling outputs
(``base.OscillationWatch``).

The rules are those of the Python reference, element by element on the same doubles, so a run
stops at the same event with the same message:

* finite: every output is finite (no NaN, no inf); when one is not, ``System.check_finite``
  runs and names it.
* watch, per coupling output with increment d = y - y_prev and previous increment d_p: a flip
  is -sign(d_p) d > |d_p| (0 and NaN are no flip); a flip counts c <- c + 1 (its start
  amplitude |d_p| taken when c was 0), anything else sets c <- 0; the run stops at the first
  output with c >= window and |d| > growth * start.

Why C: the watch is ~8 numpy calls and the finite check one sum and a Python test per event,
40-50 us per event inside the main job's run with cold caches (i14_s11a, i14_s12a), against
~3 us for one ``ctypes`` call over the same buffers.  The library is built by
``compiled_rodas.shared_library`` (cached, once per machine); without a C compiler the Python
pair runs instead.
"""
from __future__ import annotations

import ctypes
import logging
import subprocess

import numpy as np

log = logging.getLogger(__name__)

SOURCE = r"""
/* the per-event checks (cosim.masters.event_checks) */
#include <math.h>
#include <stdint.h>
/* Y[n[0]]: every output; idx[n[1]]: the coupling outputs in Y; per coupling: last, dp (the
   previous increment), d (scratch), count, start.  st in: [0] a previous Y seen, [1] window,
   [2] growth; out: [3] the coupling that oscillates.  Returns bit 1: some output not finite,
   bit 2: an oscillation (st[3]); the watch's buffers are left as the Python watch leaves them. */
int event_checks(const double *Y, const int64_t *n, const int64_t *idx, double *last, double *dp, double *d,
                 int64_t *count, double *start, double *st) {
  const int64_t ny = n[0], nc = n[1];
  int code = 0;
  for (int64_t i = 0; i < ny; i++) if (!isfinite(Y[i])) { code = 1; break; }
  if (st[0] == 0.0) {
    for (int64_t k = 0; k < nc; k++) last[k] = Y[idx[k]];
    st[0] = 1.0;
    return code;
  }
  int flips = 0;
  for (int64_t k = 0; k < nc; k++) {
    double y = Y[idx[k]], p = dp[k];
    double dk = y - last[k];
    int flip = p > 0.0 ? (-dk > p) : p < 0.0 ? (dk > -p) : 0;
    d[k] = dk;
    if (flip) { if (count[k] == 0) start[k] = fabs(p); count[k] += 1; flips = 1; }
    else count[k] = 0;
  }
  if (flips) {
    const double window = st[1], growth = st[2];
    for (int64_t k = 0; k < nc; k++)
      if ((double)count[k] >= window && fabs(d[k]) > growth * start[k]) { st[3] = (double)k; return code | 2; }
  }
  for (int64_t k = 0; k < nc; k++) { dp[k] = d[k]; last[k] = Y[idx[k]]; }
  return code;
}
"""

_LIB: list = []      # the loaded library, or None when it cannot be built (once per process)


def _event_checks_function():
    if not _LIB:
        from .compiled_rodas import shared_library
        try:
            path, _ = shared_library(SOURCE, "checks")
            fn = ctypes.CDLL(str(path)).event_checks
            fn.argtypes, fn.restype = [ctypes.c_void_p] * 9, ctypes.c_int
            _LIB.append(fn)
        except (OSError, subprocess.SubprocessError) as exc:
            log.warning("no compiled event checks (%s); the Python checks run", str(exc).strip()[:300])
            _LIB.append(None)
    return _LIB[0]


class EventChecks:
    """``system.check_finite`` and ``watch.check`` (a ``base.OscillationWatch``) of one event on
    ``system.output_vector()`` in one C call (module docstring); ``compiled`` False, or no C
    compiler: the two Python checks.  The watch's ``window`` and ``growth`` are read at every
    call."""

    def __init__(self, system, watch, compiled: bool = True):
        self.system, self.watch = system, watch
        self._fn = _event_checks_function() if compiled else None
        if self._fn is None:
            return
        nc = len(system.coupling_refs)
        self._Y = system.output_vector()           # the buffer output_vector() fills
        self._n = np.array([len(self._Y), nc], dtype=np.int64)
        self._idx = np.asarray(system._coupling_index, dtype=np.int64)
        self._last, self._dp, self._d, self._start = (np.zeros(nc) for _ in range(4))
        self._count = np.zeros(nc, dtype=np.int64)
        self._st = np.zeros(4)
        self._args = [a.ctypes.data for a in (self._Y, self._n, self._idx, self._last, self._dp, self._d,
                                              self._count, self._start, self._st)]

    def reset(self) -> None:
        self.watch.reset()
        if self._fn is not None:
            for a in (self._last, self._dp, self._d, self._start, self._count, self._st):
                a.fill(0)

    def __call__(self, t: float, outputs: np.ndarray) -> None:
        if self._fn is None:
            self.system.check_finite(t, outputs)
            self.watch.check(t, outputs)
            return
        if outputs is not self._Y:
            self._Y[:] = outputs
        st = self._st
        st[1], st[2] = self.watch.window, self.watch.growth
        code = self._fn(*self._args)
        if code & 1:
            self.system.check_finite(t, outputs)
        if code & 2:
            k = int(st[3])
            raise self.watch.error(t, k, int(self._count[k]), float(self._d[k]), float(self._start[k]))


"""Discrete updates of block components as data, applied by the compiled step loop without Python.

Between two events of the components outside the block (camera frames, controller samples) the
hybrid master's events are the block's own: a zero-order hold taking its source (the valves' DAC
latch at k T, ``held_inputs``), a stepper's micro-step (a pulse pump's count, a time event at an
instant computed from its state), and master steps at ``step``.  Each of them costs a round trip
into Python (propose, the end of the interval, the latch, the restart, the checks, the record:
~150 us at s12-a).  A component opts in by describing its time event as data
(``ContinuousComponent.compiled_time_event``); when every block component with a schedule or a
time event does, ``rodas_events`` (C, in the block's RODAS4 library) runs the master's steps to the
next event outside the block in one call, and the Python master only records them.

The kinds the loop knows (one C routine each, their parameters from the component):

* **zero-order hold** (``held_inputs``, the valves' DAC): held input j, period T_j, outside source
  value s_j (constant until the next event outside the block).  The next hold instant at which it
  changes is (floor(t / T_j + 1e-9) + 1) T_j if s_j differs from the held value, and at a master
  time t with |t - round(t / T_j) T_j| <= 1e-9 T_j the held value becomes s_j
  (``ContinuousBlock.next_latch`` / ``latch``).
* :class:`LevelCounter` (the pulse pump): a state v integrating q = g u_r (u_r an outside input,
  q = 0 where v >= v_max and q > 0 or v <= 0 and q < 0) and a count n of the levels k dV it passed.
  Level k is reached at (k - phi) dV (phi the pump's micro-step phase).  The next event is the
  instant v reaches the next level, t + ((n + 1 - phi) dV - v) / g / q g (q > 0; (n - phi) dV for
  q < 0), if that level is inside [0, v_max]; at it n = floor(c / dV + phi + tol) (q > 0) or
  ceil(c / dV + phi - tol) - 1 (q < 0), c = v clipped to [0, v_max] (``SyringePump.next_event_time`` /
  ``time_event``, the same floating-point operations in the same order).
* :class:`OnInputChange`: a time event that acts only where one of the component's outside inputs
  changed (the transport's release edge).  Inside one call of the loop the outside inputs other
  than held ones are constant and the master applied the event in Python at the event that changed
  them, so the loop has nothing to do.

What the loop does per master step is what ``HybridMaster`` does in Python (the same expressions):
the step h = min(step, t_end - t, next hold - t), cut to the next level-counter event and to the
table of the outside components' next events; the solver restarted at t if the last step ended
with a time event or a changed held input (scale max(scale, |X|), atol = rtol scale, F at the start,
the step size kept from before the restart, the indicators); ``rodas_run`` to t + h (returning at an
indicator's sign change, which Python locates as before); at the step's end the level counters'
time events if due, the holds' latch, and the counters' events again if a held input changed.  The
loop stops before the bookkeeping of a step that ends at an outside component's event or at the
run's end (Python finishes that step as before), at a state event, after ``capacity`` steps (a
buffer of rows) and on a failure.  Each step it took leaves a row (t, t_load, X, P): the master
loads the block there, runs the finite and oscillation checks and records it, so the recorded
series and the checks are those of the Python loop.

Sample reads (``HybridMaster`` module docstring): while a reader's sample instant t_s (a camera's
exposure midpoint) lies before the master step's end, the loop calls ``rodas_run`` one solver step at
a time (the same steps: its state is carried in y, f, z and io between calls) and after each step
that covers t_s writes a read row (reader, t_s, X(t_s), P), X(t_s) the step's cubic Hermite in the
operations of ``rodas.HermiteDense``, and the reader's next instant as
``Component.next_sample_time(t_s + delta)`` computes it; a step with an indicator sign change is
read by Python after the root is located.  Python steps each reader at its rows' instants, so the
reads equal the Python loop's to the bit.  A master step that could hold more reads than the
buffer has room for is left to Python.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# ev[] header (doubles): the master time, the run's end and the step cap in, the counters out
(EV_TM, EV_TEND, EV_H, EV_EPS, EV_RESTART, EV_LAST_H, EV_RTOL, EV_ATOL, EV_NTAB, EV_NHOLD, EV_NCNT, EV_CAP,
 EV_ROWS, EV_RESTARTS, EV_MAX_STEPS, EV_SOLVER_STEPS, EV_NFEV, EV_NJEV, EV_NP, EV_STEP, EV_BLOCK_EVENT,
 EV_SETTLE, EV_NREAD, EV_READS, EV_READ_CAP) = range(25)
EV_HEADER = 25      # the tables start at ev[25]
# what ``HybridMaster._block_events`` reports after a call of the loop
TAKEN, INTEGRATED, PYTHON = "taken", "integrated", "python"
CNT_FIELDS = 8      # value state, count state, P index of the rate input, gain, level, upper, tol, phase
HOLD_FIELDS = 3     # P index, period, source value
READ_FIELDS = 4     # next sample instant, period, offset, the master's event delta

EVENTS_C = r"""
/* ---- the master's block events in C (cosim.masters.compiled_events) ---- */
static double ev_rate(const double *c, const double *x, const double *p) {
  double q = c[3] * p[(int)c[2]];
  double v = x[(int)c[0]];
  if ((v >= c[5] && q > 0) || (v <= 0 && q < 0)) q = 0.0;
  return q;
}

/* the first level-counter event strictly after t (SyringePump.next_event_time, HybridMaster._bound) */
static double ev_bound(const double *cnt, int ncnt, double t, const double *x, const double *p) {
  double te = INFINITY;
  for (int k = 0; k < ncnt; k++) {
    const double *c = cnt + 8 * k;
    double q = ev_rate(c, x, p), v = x[(int)c[0]], n = x[(int)c[1]];
    double target = (q > 0 ? n + 1 - c[7] : n - c[7]) * c[4];
    if (q != 0 && 0 <= target && target <= c[5]) {
      double dv = (target - v) / c[3];
      double s = dv / q * c[3];
      if (s > 0) { double e = t + s; if (t < e && e < te) te = e; }
    }
  }
  return te;
}

/* the counters' time events (SyringePump.time_event): the levels passed join the count */
static void ev_time_events(const double *cnt, int ncnt, double *x, const double *p) {
  for (int k = 0; k < ncnt; k++) {
    const double *c = cnt + 8 * k;
    double q = ev_rate(c, x, p);
    if (q != 0) {
      double v = x[(int)c[0]];
      v = 0.0 > v ? 0.0 : v;          /* min(max(v, 0), upper) as Python's */
      v = c[5] < v ? c[5] : v;
      double r = v / c[4] + c[7];
      x[(int)c[1]] = q < 0 ? ceil(r - c[6]) - 1.0 : floor(r + c[6]);
    }
  }
}

/* The sample reads of the solver step just taken, (io[11], io[0]] (HybridMaster._read_samples): for
   each reader j whose instant r[0] is in it, a row (j, t_s, X(t_s), P) into reads, X(t_s) the step's
   cubic Hermite (rodas.HermiteDense, the same operations), and the reader's next instant
   (Component.next_sample_time at t_s + delta, the same operations).  Returns the rows written. */
static int ev_reads(double *rd, int nread, const double *y_old, const double *f_old, const double *y,
                    const double *f, const double *p, int np_, const double *io, double *reads, int n) {
  const double t0 = io[11], t1 = io[0], hh = t1 - t0;
  for (int j = 0; j < nread; j++) {
    double *r = rd + 4 * j;
    while (r[0] <= t1) {
      double x = (r[0] - t0) / hh;
      double *row = reads + (long)n * (2 + N + np_);
      row[0] = j; row[1] = r[0];
      for (int i = 0; i < N; i++) {
        double d = y[i] - y_old[i], a = hh * f_old[i], b = hh * f[i];
        row[2 + i] = y_old[i] + x * (a + x * (3 * d - 2 * a - b + x * (a + b - 2 * d)));
      }
      for (int i = 0; i < np_; i++) row[2 + N + i] = p[i];
      n++;
      r[0] = (floor((r[0] + r[3] - r[2]) / r[1] + 1e-9) + 1) * r[1] + r[2];
    }
  }
  return n;
}

/* Master steps from ev[0] (module docstring of cosim.masters.compiled_events); y, f, z and io as
   rodas_run's (the solver at its last step end), scale the states' scales.  Rows of
   (t, t_load, X, P) into rows, the sample reads' rows (ev_reads) into reads.  Returns 0 (a step integrated to an outside event or the run's end:
   Python finishes it; its h in ev[19], the counters' next event in ev[20]), 5 (at a step boundary: rows full or a step that does not advance),
   3 (a sign change inside a step), 4 (max_steps), 1 / 2 (rodas_run's failures). */
CASADI_SYMBOL_EXPORT int rodas_events(double *p, double *y, double *f, double *atol, double *y_old, double *f_old,
                                      double *z, double *z_old, double *io, double *ev, double *scale, double *rows,
                                      double *reads) {
  const int ntab = (int)ev[8], nhold = (int)ev[9], ncnt = (int)ev[10], cap = (int)ev[11], np_ = (int)ev[18];
  const int nread = (int)ev[22], read_cap = (int)ev[24];
  const double *tab = ev + %(header)d, *cnt = ev + %(header)d + ntab + 3 * nhold;
  double *hold = ev + %(header)d + ntab, *rd = ev + %(header)d + ntab + 3 * nhold + 8 * ncnt;
  int reads_n = 0;
  const double t_end = ev[1], H = ev[2], eps = ev[3], rtol = ev[6], atol_fixed = ev[7];
  const int nz = (int)io[15];
  double tm = ev[0];
  int rows_n = 0, code = 5;
  double nfev = 0.0, njev = 0.0;
  if (ev[21] == ev[21]) {    /* the settle Python left (outside inputs changed at t_load = ev[21]): a row */
    ev_time_events(cnt, ncnt, y, p);
    double *row = rows;
    row[0] = tm; row[1] = ev[21];
    for (int i = 0; i < N; i++) row[2 + i] = y[i];
    for (int i = 0; i < np_; i++) row[2 + N + i] = p[i];
    rows_n = 1;
  }
  for (;;) {
    if (rows_n >= cap) { code = 5; break; }
    /* propose (HybridMaster.propose): the step cap, the run's end, the next hold change */
    double h = t_end - tm < H ? t_end - tm : H;
    for (int j = 0; j < nhold; j++) {
      double T = hold[3 * j + 1];
      if (hold[3 * j + 2] != p[(int)hold[3 * j]]) {
        double tl = (floor(tm / T + 1e-9) + 1) * T - tm;
        if (tl < h) h = tl;
      }
    }
    double block_event = ev_bound(cnt, ncnt, tm, y, p);
    if (block_event < tm + h) h = block_event - tm;
    for (int j = 0; j < ntab; j++) if (tm < tab[j] && tab[j] < tm + h) h = tab[j] - tm;
    if (!(tm + h > tm)) { code = 5; break; }     /* Python raises its message */
    double t_bound = tm + h, next_read = INFINITY;
    int need = 0;      /* the reads this step can hold: room for them, or Python takes it */
    for (int j = 0; j < nread; j++) {
      if (rd[4 * j] < next_read) next_read = rd[4 * j];
      if (rd[4 * j] <= t_bound) need += (int)((t_bound - rd[4 * j]) / rd[4 * j + 1]) + 2;
    }
    if (reads_n + need > read_cap) { code = 5; break; }
    if (ev[4] != 0.0) {     /* the restart (HybridMaster._start, Rodas.reset) at the master time */
      for (int i = 0; i < N; i++) {
        double s = fabs(y[i]);
        scale[i] = (scale[i] != scale[i] || s != s) ? NAN : (s > scale[i] ? s : scale[i]);
        atol[i] = atol_fixed == atol_fixed ? atol_fixed : rtol * scale[i];
      }
      if (rodas_eval(%(rhs)s, tm, y, p, f)) { code = 2; break; }
      nfev += 1.0;
      io[0] = tm; io[2] = ev[5]; io[3] = 0.0;    /* the size wanted before the restart (HybridMaster._start) */
#if NZC > 0
      if (nz && rodas_eval(%(z)s, tm, y, p, z)) { code = 2; break; }
#endif
      ev[4] = 0.0; ev[13] += 1.0;
      io[1] = t_bound;
    } else if (io[0] < t_bound) {
      io[1] = t_bound;
    }
    if (io[0] < t_bound) {
      int rc;
      for (;;) {     /* one rodas_run to the bound, or one step per call while a read is due before it */
        int one = next_read <= t_bound;
        double left = ev[14] - ev[15] + 1;
        io[10] = one ? 1.0 : (left < 2147483647.0 ? left : 2147483647.0);
        rc = rodas_run(p, y, f, atol, y_old, f_old, z, z_old, io, 0);
        nfev += io[13]; njev += io[14];
        ev[15] += io[12];
        if (io[12] > 0) ev[5] = io[2];
        if (one && rc == 4) rc = 0;        /* the one step taken, short of the bound */
        if (one && rc == 0 && io[12] > 0) {   /* a step with a sign change: Python reads it after the root */
          reads_n = ev_reads(rd, nread, y_old, f_old, y, f, p, np_, io, reads, reads_n);
          next_read = INFINITY;
          for (int j = 0; j < nread; j++) if (rd[4 * j] < next_read) next_read = rd[4 * j];
        }
        if (rc || ev[15] > ev[14] || !(io[0] < t_bound)) break;
      }
      if (rc) { code = rc; break; }
      if (ev[15] > ev[14]) { code = 4; break; }
    }
    double reached = io[0];
    double tm_next = tm + (reached - tm);
    int outside = !(tm_next < t_end - eps);
    double due = reached + 1e-12 * (1.0 > fabs(reached) ? 1.0 : fabs(reached));
    for (int j = 0; j < ntab; j++) if (tab[j] <= due) outside = 1;
    if (outside) {       /* Python finishes this step (events, latch, settle): its h and block event */
      ev[19] = h; ev[20] = block_event; code = 0; break;
    }
    if (reached >= block_event) { ev_time_events(cnt, ncnt, y, p); ev[4] = 1.0; }
    int changed = 0;
    for (int j = 0; j < nhold; j++) {
      double T = hold[3 * j + 1];
      int m = (int)hold[3 * j];
      if (fabs(reached - nearbyint(reached / T) * T) <= 1e-9 * T && p[m] != hold[3 * j + 2]) {
        p[m] = hold[3 * j + 2]; changed = 1;
      }
    }
    if (changed) { ev_time_events(cnt, ncnt, y, p); ev[4] = 1.0; }
    double *row = rows + (long)rows_n * (2 + N + np_);
    row[0] = tm_next; row[1] = reached;
    for (int i = 0; i < N; i++) row[2 + i] = y[i];
    for (int i = 0; i < np_; i++) row[2 + N + i] = p[i];
    rows_n++;
    tm = tm_next;
  }
  ev[0] = tm; ev[12] = rows_n; ev[16] = nfev; ev[17] = njev; ev[23] = reads_n;
  return code;
}
"""


@dataclass(frozen=True)
class LevelCounter:
    """A time event as data (module docstring): the count state ``count_state`` of the levels
    k ``level`` that the state ``value_state``, integrating ``gain`` times the input ``rate_input``,
    has passed inside [0, ``upper``], level k reached at (k - ``phase``) ``level``; ``tol`` the
    fraction of a level within which a level counts as reached.  Indices are the component's own
    (state and input order)."""
    value_state: int
    count_state: int
    rate_input: int
    gain: float
    level: float
    upper: float
    tol: float
    phase: float = 0.0


@dataclass(frozen=True)
class OnInputChange:
    """A time event that acts only at a change of the component's inputs ``inputs`` (indices),
    which must come from outside the block and not be held (module docstring)."""
    inputs: tuple


class EventPlan:
    """The data ``rodas_events`` reads for one block (built by :func:`plan`, or None when some
    block component's schedule or time event is not data), and the rows it writes."""

    capacity = 64
    read_capacity = 16

    def __init__(self, block, holds, counters, edge_inputs, readers=(), event_delta=0.0):
        self.block, self.n, self.n_p = block, block.n, len(block.compiled._p)
        self.holds = holds           # (block hold key, P index, period, source component, output, factor)
        self.edge_inputs = edge_inputs   # positions in ``outside_inputs`` of the OnInputChange components' inputs
        self.counters = np.array(counters, float).reshape(-1, CNT_FIELDS)
        self.rows = np.zeros((self.capacity, 2 + self.n + self.n_p))
        # the sample reads (HybridMaster._read_samples): the readers' (period, offset), rows (j, t_s, X, P)
        self.readers = [(c.sample_period, c.sample_offset) for c in readers]
        self.event_delta = float(event_delta)
        self.reads = np.zeros((self.read_capacity, 2 + self.n + self.n_p))
        self._ev = None

    def defers(self, before: list, after: list) -> bool:
        """Whether the block's reaction to its outside inputs changing from ``before`` to ``after``
        (lists of ``ContinuousBlock.outside_inputs``) is data to the C loop: no input of an
        ``OnInputChange`` component changed (its time event is Python's)."""
        for j in self.edge_inputs:
            if before[j] != after[j]:
                return False
        return True

    def ev(self, tabled: list[float], reads: list[float] = ()) -> np.ndarray | None:
        """The ev[] array with the outside components' next events ``tabled``, the readers' next
        sample instants ``reads`` and the holds' current source values (constant until the next of
        those events); None when one of those is NaN (the Python loop's settle restarts at every
        step then)."""
        nt, nh, nr = len(tabled), len(self.holds), len(self.readers)
        ev = self._ev
        if ev is None or ev[EV_NTAB] != nt:
            at = EV_HEADER + nt + HOLD_FIELDS * nh
            ev = self._ev = np.zeros(at + self.counters.size + READ_FIELDS * nr)
            ev[EV_NTAB], ev[EV_NHOLD], ev[EV_NCNT] = nt, nh, len(self.counters)
            ev[EV_CAP], ev[EV_NP] = self.capacity, self.n_p
            ev[EV_NREAD], ev[EV_READ_CAP] = nr, self.read_capacity
            ev[at:at + self.counters.size] = self.counters.ravel()
            for j, (_key, m, T, *_src) in enumerate(self.holds):
                ev[EV_HEADER + nt + 3 * j:EV_HEADER + nt + 3 * j + 2] = (m, T)
            self._read_at = at + self.counters.size
            for j, (T, h) in enumerate(self.readers):
                ev[self._read_at + READ_FIELDS * j + 1:self._read_at + READ_FIELDS * (j + 1)] = (T, h, self.event_delta)
        ev[EV_HEADER:EV_HEADER + nt] = tabled
        if nr:
            ev[self._read_at:self._read_at + READ_FIELDS * nr:READ_FIELDS] = reads
        at = EV_HEADER + nt + 2
        for _key, _m, _T, src, o, f in self.holds:
            v = src.y[o] * f
            if v != v:
                return None
            ev[at] = v
            at += HOLD_FIELDS
        return ev


def plan(master) -> EventPlan | None:
    """The event plan of a hybrid master's block, or None: the compiled step loop is not in C
    with compiled indicators, a component outside the block is stepped at communication points or
    has direct feedthrough, or a block component with a schedule or a time event does not give it
    as data (``compiled_time_event``)."""
    block = master.block
    c = block.compiled
    if not master._loop_in_c or master.cosim or master._asked or master._refreshed_outside \
            or master._cvodes is not None or c is None or (block.has_indicators and c.Z is None):
        return None
    kinds = {}
    for k, comp in enumerate(block.comps):
        has_schedule = comp in master._scheduled
        if has_schedule or k in block._with_time_event:
            kind = comp.compiled_time_event()
            if kind is None or (has_schedule and not isinstance(kind, LevelCounter)):
                return None
            kinds[k] = kind
    p_index = {(k, i): m for m, (k, i, *_rest) in enumerate(c.outside)}
    for k, kind in kinds.items():     # inputs that change inside the loop (linked or held): not data
        if isinstance(kind, OnInputChange) and any((k, i) not in p_index or (k, i) in block.holds
                                                   for i in kind.inputs):
            return None
    counters = []
    for k, kind in kinds.items():
        if not isinstance(kind, LevelCounter):
            continue
        m = p_index.get((k, kind.rate_input))
        if m is None:      # the rate comes from inside the block: not constant between steps
            return None
        off = block.slices[k].start
        counters.append([off + kind.value_state, off + kind.count_state, m, kind.gain, kind.level, kind.upper,
                         kind.tol, kind.phase])
    holds = []
    for key, T, src, o, f in block._holds:
        if src is None or key not in p_index:
            return None
        holds.append((key, p_index[key], T, src, o, f))
    if not all(math.isfinite(T) and T > 0 for _k, _m, T, *_r in holds):
        return None
    position = {(k, i): j for j, (k, i, *_rest) in enumerate(block._outside_links)}
    edge_inputs = [position[(k, i)] for k, kind in kinds.items() if isinstance(kind, OnInputChange)
                   for i in kind.inputs if (k, i) in position]
    comps = master.system.components
    return EventPlan(block, holds, counters, edge_inputs, [comps[n] for n in master._readers], master.event_delta)

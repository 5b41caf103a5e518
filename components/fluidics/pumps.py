"""Stepper-driven syringe pump (Harvard PHD 2000 class, thesis section 4.5).

Physics and assumptions
-----------------------
The pusher block moves the plunger at speed v; the delivered flow is

    Q = (syringe volume / stroke) * v          (thesis eq. 4.22)

Syringes of the thesis: Hamilton 1705 gastight glass, 50 uL over 50.8 mm; ordinary plastic
laboratory syringe, 10 mL over 50 mm (both pumps in the experiments of 5.1.3 used 10 mL).

The pusher is driven by a stepper motor through a lead screw, so the plunger advances in
discrete micro-steps of length delta = full_step / microstepping.  Each micro-step delivers
the volume dV = A delta (A = volume/stroke).  At a commanded mean flow Q the steps come at
the frequency f = v / delta = Q / dV, so at low rates the flow is a pulse train.  The model
keeps the *ideal* (continuous) delivered volume V*(t) = gain * int Q_cmd dt as its state and
delivers n dV, n = floor(V*/dV + phi), through the rise below (``fidelity="pulse"``) or V* itself
(``fidelity="mean"``).  phi (``step_phase``, 0 <= phi < 1) is the fraction of a micro-step the
pusher has already travelled at t = 0, i.e. where the motor sits between two micro-steps when
the pump starts (a detail of its firmware, not in the PHD 2000 specification): with phi = 0 the
first micro-step comes once V* reaches dV and the staircase lags V* by dV/2 on average (half a
micro-step period in time: 50 ms at 0.5 uL/min with the 250 uL syringe); phi = 1/2 centres it
on V*; averaged over a uniformly distributed phi it is V*, the mean fidelity.  The main job
captures at 3.917 s with phi = 0, 3.883 s with phi = 1/2 and 3.867 s in mean fidelity
(scenarios/results/bench/i14_s13d/README.md).  Each step is an exact volume increment, so the
delivered volume is exact at any macro step.

Micro-step rise (``fidelity="pulse"``): the pusher does not jump; each micro-step is the step
response of the motor and its load, taken critically damped (the fastest response without
overshoot) at the natural frequency f_n = ``step_natural_frequency``, w = 2 pi f_n:

    V(t) = sum_k dV [1 - (1 + w s_k) exp(-w s_k)],   s_k = t - t_k  (t_k: k-th step time)

i.e. the delivered volume obeys V'' + 2 w V' + w^2 V = w^2 n dV, n = floor(V*/dV + phi) the
micro-steps taken.  Default f_n 150 Hz: 10-90 % rise 3.36/w = 3.6 ms, within 5 % after 4.74/w =
5.0 ms ("a few ms"; a stepper-driven carriage rings near 100 Hz, electronics.stackexchange
174029; the lead screw's friction is taken to damp it critically - an assumption, no PHD 2000
datasheet value).  ``step_natural_frequency`` of the order of 1e5 Hz recovers the
instantaneous staircase.

Where f_n would come from (issue 14, session 13; scenarios/results/bench/i14_s13d/README.md):
the rotor's small-amplitude resonance f_n = sqrt(k / J) / (2 pi), k = N_r T_h its stiffness
about a (micro-)step position (D. W. Jones, Control of Stepping Motors, "Resonance").  A
NEMA 17 motor (T_h 0.4 N m, N_r = 50 teeth, rotor 54 g cm^2, catalogue values) gives
k = 20 N m/rad and f_n ~ 300 Hz; the lead screw's inertia (~1.5 g cm^2 for 6 x 150 mm steel)
and the liquid's load (p A ~ 1e-5 N at a few Pa on the 250 uL barrel's 4.2 mm^2, ~1e-9 N m at
the screw) hardly move it.  So the default is within 2x of a catalogue value; its critical
damping is not: a stepper rings at every step (it is lightly damped), and what damps this one
is the Coulomb friction of the guide rods and the plunger seal, which also makes real pumps
stick and slip.  Measured flow from syringe pumps fluctuates at the step frequency (Li et al.,
Lab Chip 14, 744 (2014)) and by more than this model's ripple: coefficient of variation 0.07
with lubricated guide rods, up to 0.34 without, at 5-100 uL/min (Leuthner and Hayden, Lab Chip
24 (2024), d3lc00698k).  For the cell the rise's shape does not matter: the main job with
f_n = 1500 Hz (a 10x faster rise) gives capture, levels, held RMS and D per level within the
camera-seed spread of 150 Hz's; what matters is the micro-step volume dV and its rate.

States, pulse fidelity: (V*, n, V, V') -- the ideal volume, the micro-step count, the delivered
volume and flow.  ``do_step`` propagates the oscillator exactly between steps, the step times
t_k interpolating V* linearly within the macro step (exact for constant flow); the output q is
then the mean flow over the step (volume(t+dt) - volume(t) = q dt).  The continuous form
(hybrid and monolithic masters, and its CasADi twin) is the same ODE, smooth between steps:
dV*/dt = gain Q_cmd, dn/dt = 0, V'' = w^2 (n dV - V) - 2 w V', q = V'; each micro-step instant
(V* reaching the next k dV, for a held command or a profile segment in closed form) is a time
event (``next_event_time``) at which ``time_event`` adds the step to n; micro-step k comes when V*
reaches (k - phi) dV.

Step size: not given in the thesis.  Default 3.175 um per full step (200-step/rev motor on a
0.635 mm = 40 TPI lead screw) with 1/16 micro-stepping, 0.198 um per micro-step -- an
assumption typical of lab syringe pumps.  The thesis's minimum travel rate, 0.18 um/min, is
then about one micro-step per 66 s.

Errors (PHD 2000 specification quoted in 4.5): accuracy +-0.35 % (a fixed bias, parameter
``accuracy_bias``) and reproducibility 0.05 % (a run-to-run gain error drawn once from
N(0, reproducibility) with ``seed``).  gain = (1 + bias) (1 + eps).

Syringe/plunger compliance is not a property of a flow source: it is a node compliance at
the pump end of the tubing and is given to ``components.fluidics.chip:ChipNetwork``
(``syringe_compliance_main``/``_cell``: 8e-14 m^3/Pa for the 10 mL plastic barrel by default;
its rubber plunger seal adds ~2.45e-13, see there).  The plunger face moves the volume
``volume``; the seal's deflection C p is stored in the chip's pump node, so pumped = out +
stored + swept holds with it.  The pump's ``compliance`` parameter is only carried for
documentation/wiring; it does not change the pump's output.

End of stroke: the pump stalls (q = 0) once the delivered volume reaches ``fill_volume``
(withdrawal stops at 0).

Profiles (``profile`` parameter, YAML value as is)
--------------------------------------------------
* a quantity: ``"30 uL/min"`` (constant);
* a list of points ``{t: 0 s, q: 0 uL/min}``; by default the flow steps to q at t and is
  held (piecewise steps); a point with ``ramp: true`` is reached by a linear ramp from the
  previous point.  Before the first point the flow is 0, after the last it is held.
``mode: follow`` ignores the profile and follows the input ``q_command`` (held or linearly
extrapolated over the step, integrated exactly).

Continuous form, mean fidelity: the state ``volume_ideal`` alone, d/dt = gain Q_cmd(t).
"""
from __future__ import annotations

import math

import numpy as np

from cosim.component import ContinuousComponent, ParameterError, Status
from cosim.units import UnitError, parse_quantity
from cosim.variables import input, output, parameter


def parse_profile(value, key: str = "profile"):
    """Return (times, rates, ramp_flags) arrays from a profile value (see module doc)."""
    try:
        if isinstance(value, (str, int, float)) and not isinstance(value, bool):
            return np.array([0.0]), np.array([parse_quantity(value, "m^3/s")]), np.array([False])
        if isinstance(value, dict):
            value = [value]
        ts, qs, ramps = [], [], []
        for point in value:
            ts.append(parse_quantity(point["t"], "s") if not (isinstance(point["t"], (int, float)) and point["t"] == 0)
                      else 0.0)
            qs.append(parse_quantity(point["q"], "m^3/s"))
            ramps.append(bool(point.get("ramp", False)))
    except (UnitError, KeyError, TypeError) as exc:
        raise ParameterError(key, value, f"bad flow profile: {exc}") from None
    ts = np.asarray(ts, float)
    if len(ts) == 0:
        raise ParameterError(key, value, "empty flow profile")
    if np.any(np.diff(ts) <= 0):
        raise ParameterError(key, value, "profile times must increase strictly")
    return ts, np.asarray(qs, float), np.asarray(ramps, bool)


class FlowProfile:
    """Piecewise-constant / piecewise-linear rate q(t) with its exact integral F(t)."""

    def __init__(self, ts, qs, ramps):
        self.ts, self.qs, self.ramps = ts, qs, ramps
        F = [0.0]
        for i in range(len(ts) - 1):
            dt = ts[i + 1] - ts[i]
            F.append(F[-1] + (0.5 * (qs[i] + qs[i + 1]) if ramps[i + 1] else qs[i]) * dt)
        self.F = np.asarray(F)

    def rate(self, t: float) -> float:
        ts, qs = self.ts, self.qs
        if t < ts[0]:
            return 0.0
        i = int(np.searchsorted(ts, t, side="right")) - 1
        if i >= len(ts) - 1:
            return float(qs[-1])
        if self.ramps[i + 1]:
            return float(qs[i] + (qs[i + 1] - qs[i]) * (t - ts[i]) / (ts[i + 1] - ts[i]))
        return float(qs[i])

    def integral(self, t: float) -> float:
        """int_0^t q dt (q = 0 before the first point)."""
        ts, qs = self.ts, self.qs
        if t <= ts[0]:
            return 0.0
        i = int(np.searchsorted(ts, t, side="right")) - 1
        s = t - ts[i]
        if i >= len(ts) - 1:
            return float(self.F[-1] + qs[-1] * s)
        if self.ramps[i + 1]:
            slope = (qs[i + 1] - qs[i]) / (ts[i + 1] - ts[i])
            return float(self.F[i] + qs[i] * s + 0.5 * slope * s * s)
        return float(self.F[i] + qs[i] * s)

    def next_breakpoint(self, t: float):
        later = self.ts[self.ts > t * (1 + 1e-12) + 1e-15]
        return float(later[0]) if len(later) else None

    def time_to_deliver(self, t: float, dv: float):
        """The s > 0 at which int_t^(t+s) q = dv, if that is before the next breakpoint (closed
        form: q constant or linear on the segment), else None."""
        q, slope = self.rate(t), 0.0
        i = int(np.searchsorted(self.ts, t, side="right")) - 1
        if 0 <= i < len(self.ts) - 1 and self.ramps[i + 1]:
            slope = (self.qs[i + 1] - self.qs[i]) / (self.ts[i + 1] - self.ts[i])
        disc = q * q + 2 * slope * dv
        if disc < 0 or (q == 0 and slope == 0):
            return None
        root = math.copysign(math.sqrt(disc), q if q != 0 else dv)
        s = 2 * dv / (q + root)          # the root of q s + slope s^2 / 2 = dv nearest 0, stable
        end = self.next_breakpoint(t)
        return s if s > 0 and (end is None or t + s < end) else None


class SyringePump(ContinuousComponent):
    """Stepper syringe pump: exact per-step volume increments; profile or follow mode."""

    variables = (
        parameter("syringe_volume", "m^3", 10e-6, "syringe nominal volume (10 mL plastic, thesis 4.5)", min=0.0, max=1e-3),
        parameter("stroke", "m", 50e-3, "plunger stroke for the nominal volume (10 mL: 50 mm; 50 uL glass: 50.8 mm)", min=0.0, max=0.5),
        parameter("fill_volume", "m^3", 0.0, "liquid loaded at t=0 (0 = full syringe)", min=0.0, max=1e-3),
        parameter("full_step", "m", 3.175e-6, "pusher travel per full motor step (assumed: 200 steps on 0.635 mm lead)", min=0.0, max=1e-3),
        parameter("microstepping", "1", 16.0, "micro-steps per full step (assumed 1/16)", min=1.0, max=256.0),
        parameter("accuracy_bias", "1", 0.0, "systematic flow error (spec +-0.35 %, thesis 4.5)", min=-0.5, max=0.5),
        parameter("reproducibility", "1", 0.0005, "run-to-run 1-sigma gain error (spec 0.05 %, thesis 4.5)", min=0.0, max=0.1),
        parameter("seed", "1", 0, "seed of the reproducibility draw", type="integer", min=0, max=4294967295),
        parameter("profile", "", "0 m^3/s", "flow profile (see module doc)", type="string"),
        parameter("mode", "", "profile", "'profile' or 'follow' (q_command input)", type="string"),
        parameter("fidelity", "", "pulse", "'pulse' (discrete micro-steps) or 'mean' (continuous)", type="string"),
        parameter("step_natural_frequency", "Hz", 150.0, "critically damped micro-step response (assumed, a few ms rise)",
                  min=1.0, max=1e6),
        parameter("step_phase", "1", 0.0, "fraction of a micro-step travelled at t = 0 (0 <= phi < 1; pulse)",
                  min=0.0, max=1.0),
        parameter("compliance", "m^3/Pa", 0.0, "syringe/plunger compliance, documentation only: give it to ChipNetwork", min=0.0, max=1e-9),
        input("q_command", "m^3/s", 0.0, "commanded flow (follow mode)"),
        output("q", "m^3/s", 0.0, "mean delivered flow over the last step", nominal=1e-12, mean_over_step=True),
        output("volume", "m^3", 0.0, "delivered volume since t = 0", nominal=1e-13),
        output("position", "m", 0.0, "plunger travel since t = 0", nominal=1e-9),
        output("step_frequency", "Hz", 0.0, "micro-step frequency at the commanded (mean) flow", nominal=1.0),
    )
    states = ("volume_ideal",)
    _TOL = 1e-9   # a micro-step counts once V* is within 1e-9 dV of its level (round-off)

    def setup(self):
        p = self.p
        if p.syringe_volume <= 0 or p.stroke <= 0:
            raise ParameterError("syringe_volume", p.syringe_volume, "syringe volume and stroke must be positive")
        if p.full_step <= 0:
            raise ParameterError("full_step", p.full_step, "step must be positive")
        if p.mode not in ("profile", "follow"):
            raise ParameterError("mode", p.mode, "mode must be 'profile' or 'follow'")
        if p.fidelity not in ("pulse", "mean"):
            raise ParameterError("fidelity", p.fidelity, "fidelity must be 'pulse' or 'mean'")
        if not 0.0 <= p.step_phase < 1.0:
            raise ParameterError("step_phase", p.step_phase, "the micro-step phase must lie in [0, 1)")
        self.phase = float(p.step_phase)
        self.area = p.syringe_volume / p.stroke  # m^3 per m of travel
        self.microstep = p.full_step / p.microstepping
        self.step_volume = self.area * self.microstep
        self.fill = p.fill_volume if p.fill_volume > 0 else p.syringe_volume
        self.profile = FlowProfile(*parse_profile(p.profile)) if p.mode == "profile" else None
        eps = np.random.default_rng(int(p.seed)).normal(0.0, p.reproducibility) if p.reproducibility > 0 else 0.0
        self.gain = (1.0 + p.accuracy_bias) * (1.0 + float(eps))
        self.omega = 2 * math.pi * p.step_natural_frequency
        self.pulse = p.fidelity == "pulse"
        if self.pulse:
            self.states = ("volume_ideal", "steps", "volume", "flow")
        self.x = np.zeros(len(self.states))
        self._last = None  # (t_end, x_end, q_mean) of the last do_step

    # ---- helpers ------------------------------------------------------------------
    def command(self, t: float, u) -> float:
        """The commanded (nominal) flow at t."""
        return self.profile.rate(t) if self.profile is not None else float(u[0])

    def _clip(self, v):
        return min(max(v, 0.0), self.fill)

    def _count(self, v: float, pulling: bool = False) -> int:
        """Micro-steps taken at ideal volume v: floor(v/dV + phi); pulling, a level reached counts as passed."""
        r = v / self.step_volume + self.phase
        return math.ceil(r - self._TOL) - 1 if pulling else math.floor(r + self._TOL)

    # ---- continuous form ------------------------------------------------------------
    def ideal_flow(self, t, x, u) -> float:
        """dV*/dt: the commanded flow times the gain, 0 at an empty or full syringe."""
        q = self.gain * self.command(t, u)
        if (x[0] >= self.fill and q > 0) or (x[0] <= 0 and q < 0):
            q = 0.0
        return q

    def derivatives(self, t, x, u):
        q = self.ideal_flow(t, x, u)
        if not self.pulse:
            return np.array([q])
        w = self.omega
        return np.array([q, 0.0, x[3], w * w * (x[1] * self.step_volume - x[2]) - 2 * w * x[3]])

    def state_nominal(self):
        """Volumes on the scale of 1 s of 1 uL/min (m^3), the flow on 1 uL/min, the count 1."""
        return np.array([1.7e-11, 1.0, 1.7e-11, 1.7e-11][:len(self.states)])

    def outputs(self, t, x, u):
        rate = abs(self.command(t, u)) / self.step_volume
        if self.pulse:
            return np.array([x[3], x[2], x[2] / self.area, rate])
        vol = self._clip(float(x[0]))
        return np.array([self.derivatives(t, x, u)[0], vol, vol / self.area, rate])

    def _update_outputs(self):
        y = self.outputs(self.t, self.x, self.u)
        last = self._last
        if last is not None and last[0] == self.t and last[1] == self.x[0]:
            y[0] = last[2]  # co-simulation: mean flow over the last step (volume exact)
        self.y[:] = y

    def next_event_time(self, t):
        """The next profile breakpoint or (pulse) micro-step instant after t."""
        nxt = self.profile.next_breakpoint(t) if self.profile is not None else None
        if self.pulse:
            q = self.ideal_flow(t, self.x, self.u)
            v, n = float(self.x[0]), float(self.x[1])
            target = (n + 1 - self.phase if q > 0 else n - self.phase) * self.step_volume
            if q != 0 and 0 <= target <= self.fill:
                dv = (target - v) / self.gain
                s = dv / q * self.gain if self.profile is None else self.profile.time_to_deliver(t, dv)
                if s is not None and s > 0 and (nxt is None or t + s < nxt):
                    nxt = t + s
        return nxt

    def time_event(self, t, x, u):
        """Pulse: the micro-steps due at t join the count n (V and V' are continuous)."""
        if self.pulse:
            q = self.ideal_flow(t, x, u)
            if q != 0:
                x[1] = self._count(self._clip(float(x[0])), pulling=q < 0)
        return x

    def _ring(self, lag, s):
        """Propagate (e, e') of e'' + 2 w e' + w^2 e = 0 over s (critically damped, exact)."""
        w = self.omega
        e, de = lag
        b = de + w * e
        decay = math.exp(-w * s)
        return np.array([(e + b * s) * decay, (de - w * b * s) * decay])

    def _rise(self, n0, lag, v0, v1, dt):
        """(count, lag) after dt, lag = (n dV - V, -V'); the staircase steps where V* (linear in
        the step) crosses a level (n - phi) dV."""
        dV, s_done = self.step_volume, 0.0
        n1 = self._count(v1, pulling=v1 < v0)
        sign = 1 if n1 > n0 else -1
        for n in range(n0 + 1, n1 + 1) if n1 > n0 else range(n0, n1, -1):
            s = min(max(((n - self.phase) * dV - v0) / (v1 - v0) * dt, s_done), dt)
            lag = self._ring(lag, s - s_done)
            lag = lag + np.array([sign * dV, 0.0])
            s_done = s
        return n1, self._ring(lag, dt - s_done)

    # ---- exact step ---------------------------------------------------------------------
    def _do_step(self, t, dt):
        v0 = float(self.x[0])
        if self.profile is not None:
            inc = self.profile.integral(t + dt) - self.profile.integral(t)
        else:
            inc = self.u[0] * dt + 0.5 * self.du[0] * dt * dt
        v1 = self._clip(v0 + self.gain * inc)
        if self.pulse:
            n0, vol0 = int(round(self.x[1])), float(self.x[2])
            n1, lag = n0, np.array([n0 * self.step_volume - vol0, -self.x[3]])
            if dt > 0:
                n1, lag = self._rise(n0, lag, self._clip(v0), v1, dt)
            vol1 = n1 * self.step_volume - lag[0]
            self.x = np.array([v1, float(n1), vol1, -lag[1]])
        else:
            vol0, vol1 = v0, v1
            self.x = np.array([v1])
        q_mean = (vol1 - vol0) / dt if dt > 0 else 0.0
        self._last = (t + dt, v1, q_mean)
        return Status.OK

    def compiled_time_event(self):
        """Follow mode, pulse fidelity: the micro-steps as a level counter (cosim.masters.compiled_events)
        of V* (state 0, rate gain q_command) counting the levels k dV in [0, fill_volume] into n
        (state 1), the operations of ``next_event_time`` and ``time_event``; None otherwise (a
        profile's breakpoints and ramps stay in Python)."""
        if not self.pulse or self.profile is not None:
            return None
        from cosim.masters.compiled_events import LevelCounter
        return LevelCounter(value_state=0, count_state=1, rate_input=0, gain=self.gain, level=self.step_volume,
                            upper=self.fill, tol=self._TOL, phase=self.phase)

    def casadi_form(self):
        """The same continuous form as CasADi expressions (components.fluidics.pump_equations)."""
        from components.fluidics.pump_equations import pump_function
        return pump_function(self)

"""TrackerController: camera-rate tracker, valve position control and experiment supervisor.

What it does each frame (period T = 1 / frame_rate, the camera's)
------------------------------------------------------------------
1. Tracker (:mod:`components.control.tracker`): associates the camera's centroid (x_meas, y_meas,
   found, t_meas) with the track (Mahalanobis gate), and filters it with a Kalman filter on
   the saddle flow about the stagnation point.  The x-axis filter state is
   (x, a_1, .., a_n, b): cell position, the valve/hydraulic lag states driven by the known
   differential command, and the unknown stagnation offset b (xs = G a_n + b); see
   :mod:`components.control.design_plant`.  Missed frames coast; the tracker declares the loss.
2. Law, on the estimate at the exposure instant t_meas = t_k - d (d the latency) and the
   commands still "in flight" (the delay buffer):
   * ``pid``: delta = (1/G)[kp x + ki e I + (kd/e) v], v = e (x - xs_est), with
     back-calculation anti-windup (tracking time 1/e); gains scheduled on e from a table
     (log-linear interpolation) produced by ``cosim tune-controller``;
   * ``lqr``: delta = delta_eq - K (z - z_eq), z = (x, a, buffer), delta_eq = -b/G,
     K from the DARE of the delay-augmented discrete model, re-solved whenever e changes
     by more than 2 % or the measured latency changes the delay structure (gain
     scheduling by re-design);
   * ``lqg`` (the shipped law): the filter estimate (w, b) at the exposure instant is
     predicted to the actuation instant t_k through the commands actually applied since
     (the command history: the state predictor), and the undelayed LQR gain acts on the
     prediction, delta = delta_eq - K_w (w(t_k) - w_eq).  The delay of the frame that
     actually arrived is used (a missed frame just predicts further).  Weights: x_ref
     = ``lqr_x_ref``; u_ref = ``lqg_u_ref``, or the ``lqg_schedule`` of ``cosim
     tune-controller`` (weight and the filter's noise intensities per e, robust to the
     +-30 % gain error: :func:`components.control.tuning.tune_lqg`; used only at the frame
     period it was tuned for), or, with neither, a
     weight chosen per e against the centroid noise, the gain error and the command limit
     (:func:`components.control.tuning.choose_lqg_weight`).  The limit +-delta_max is
     applied before the command enters the history, so the predictor knows the clipped
     command and nothing winds up (no integrator: the offset b is the filter's);
   * ``robust``: a fixed-order controller D(lam) G delta = -N(lam) y outside the LQG family
     (integral action trims b), searched for the least noise gain among designs stable for
     every true/model gain in [0.7, 1.3] (:mod:`components.control.robust_law`), scheduled on
     e (``robust_schedule``, or the tuning file's ``robust_schedules`` at this frame rate);
     y is the measured centroid of the frame (the tracker's prediction when none was
     associated); run as a recursion on the measured y and the APPLIED (clipped) commands,
     so nothing winds up; it works in G delta, so a change of G with the level is fed forward;
   * ``scheduled``: ``lqg`` below e = ``robust_above`` (or the tuning file's ``robust_above``
     at this frame rate: ~0.85 x the e the LQG holds at +-30 % in the device), ``robust`` at
     and above it.  The LQG captures and centres the cell (it has no slow integrator: the
     robust law's integrator mode, its pole at the design's radius bound 0.99, takes ~1 s to
     pull in a capture offset of ~2 um); the robust law holds the top levels.  Bumpless
     transfer: the robust recursion runs every frame on the measured y and the APPLIED
     command whichever law is in control, so at the switch its histories are the loop's
     (with y ~ 0 and s settled its first command is the applied one); the LQG's state is the
     tracker's filter, which runs throughout.  The switch is a function of e alone (the
     filter's models are cached per e): the e the laws use is the model estimate from the
     commanded flows, smooth in time, so it does not chatter;
   * ``off``: no control (the bench's situation before its Simulink loop worked, 5.1.4).
   The differential command is limited to +-delta_max and applied around the bias:
   command_left = bias + delta/2, command_right = bias - delta/2, each clipped to
   [command_min, command_max].  For the one-actuator DualValve (fig. 5.27) the output
   command_differential = dual_bias + delta carries the same law (its plant_gain is the
   dual valve's d xs / d command).  The sign and size of G = d xs / d delta come from the
   device models (:func:`components.control.tuning.linearise_device`).
3. Supervisor (:mod:`components.control.supervisor`): fill -> inject -> capture -> hold -> ramp ->
   done | lost, commanding the pumps (follow mode) and recording capture and loss.

Strain rate: with ``strain_rate_source: model`` (the device scenarios) e is the online
estimate of :mod:`components.control.strain_rate_estimate` (the commanded pump flows through
a copy of the chip model, parameters ``flow_model``, valves at ``flow_model_gap``; with
``flow_model_valve``, the device's default, the chip and both membrane valves at the bias); the
``strain_rate`` input is then not read (it is for the linear theory loops only).  The
estimate also feeds the planned flow steps forward into the gain schedule: a level change
re-designs the law along the chip's predicted response, before the camera sees it.

Plant gain against e: with ``plant_gain_schedule`` (commissioned from the two-way plant,
:mod:`components.control.commissioning`) every use of G (the filter's model xs = G a_n + b,
the laws' normalisation and equilibrium -b/G, the LQG design) takes G at the e the laws
use, log-log interpolated (:func:`components.control.design_plant.gain_schedule`): on the
two-way valve G ~ e^-0.8, so the true G is 0.57x the first level's at 1 uL/min (outside
the robust design's 0.7 margin) and ~3x at the 15 fps capture flow.  With the valve-chip e
model and rows that carry their gap, G also follows the model valves' gap h, G ~ h^n (n ~ 1),
on a log grid of ``GAP_QUANTUM`` (a short climb runs at gaps well below a hold's: 0.83 x G at
1000 fps, 386 1/s).

Capture at low e: with ``capture_eT`` > 0 the flow during fill, inject, capture and the
first hold is the one the model gives e T = capture_eT (at most the first level's), so the
saddle grows by at most exp(capture_eT) per frame while the track is confirmed; then the
levels are ramped.

Assumptions: the flow near the centre is the linear saddle (valid within a fraction of the
channel width W of the centre); the valve/hydraulic response about the bias is linear with
first-order lags.  Thesis: 4.3.6 (60 fps camera, Simulink,
DAC, two amplifiers), 5.1.4 and 5.2.2 (manual control lost the cell as the flow rose),
5.4.2 (valve), 6.1.
"""
from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import yaml

from cosim.component import DiscreteComponent, ParameterError, SimulationTerminated
from cosim.variables import input, output, parameter

from components.control.design_plant import (PlantDesign, actuator_equilibrium, actuator_states, actuator_stages,
                                             estimator_model, gain_schedule, lqr_gain)
from components.control.predictor_gains import undelayed_gains
from components.control.strain_rate_estimate import StrainRateEstimator, ValveChipStrainRateEstimator
from components.control.supervisor import Phase, Supervisor, SupervisorConfig, parse_levels
from components.control.tracker import LossReason, SaddleTracker, TrackerConfig
from components.control.robust_law import RobustLaw
from components.control.tuning import schedule_interpolator

GAP_QUANTUM = 0.01          # log step of the gap G follows (G ~ h: 0.5 % of G at most)
# The tuning file (41 kB of schedules) is parsed by libyaml's safe loader where PyYAML has it: the
# same document as yaml.safe_load in ~0.1x its time (10 against 114 ms of the main job's set-up).
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
LQG_KEYS = 8                # 2 % keys of e whose predictor laws are designed together (_design_lqg_keys)

# Gains from `cosim tune-controller` on the default PlantDesign (60 fps, 1 frame latency,
# G = 20 um/V, tau_valve 2 ms, tau_hydraulic 5 ms, robust over plant gain x0.75..x1.33).
DEFAULT_PID_SCHEDULE = [
    {"strain_rate": 2.0, "kp": 6.855, "ki": 5.143, "kd": 0.201},
    {"strain_rate": 5.0, "kp": 4.008, "ki": 1.172, "kd": 0.227},
    {"strain_rate": 10.0, "kp": 2.532, "ki": 0.306, "kd": 0.351},
    {"strain_rate": 20.0, "kp": 1.551, "ki": 0.0636, "kd": 0.522},
]


def interpolate_schedule(schedule, e: float) -> tuple[float, float, float]:
    """(kp, ki, kd) at strain rate e, linear in log(e), clamped at the table's ends."""
    rows = sorted(schedule, key=lambda r: float(r["strain_rate"]))
    le = [math.log(max(float(r["strain_rate"]), 1e-9)) for r in rows]
    x = math.log(max(e, 1e-9))
    return tuple(float(np.interp(x, le, [float(r[k]) for r in rows])) for k in ("kp", "ki", "kd"))


class TrackerController(DiscreteComponent):
    """Tracker + valve position control + supervisor at the camera frame rate."""

    variables = (
        # ---- timing and plant model ----
        parameter("frame_rate", "Hz", 60.0, "controller rate = camera frame rate (thesis 4.3.6)", min=1e-3, max=1e5),
        parameter("latency", "s", 1.0 / 60.0, "camera latency exposure->available, design value", min=0.0, max=1.0),
        parameter("law", "", "pid", "pid | lqr | lqg | robust | scheduled | off", type="string"),
        parameter("plant_gain", "m/V", 20e-6, "G = dxs/ddelta about the bias (linearise_device)", min=-1.0, max=1.0),
        parameter("plant_gain_schedule", "", [], "[{strain_rate, plant_gain}]: G against e (commissioning: "
                  "the two-way plant's G falls with the flow); empty = plant_gain at every e", type="string"),
        parameter("model_gain_factor", "", 1.0, "the model's G = this x the commissioned G (a deliberate "
                  "model error: the envelope's +-30 % gain cases)", min=0.1, max=10.0),
        parameter("tau_valve", "s", 2e-3, "valve (voice coil + membrane) lag", min=0.0, max=10.0),
        parameter("tau_hydraulic", "s", 5e-3, "hydraulic RC lag valve->cross slot", min=0.0, max=100.0),
        parameter("valve_fn", "Hz", 0.0, "> 0: second-order valve model (natural frequency) instead of tau_valve", min=0.0, max=1e5),
        parameter("valve_zeta", "1", 0.0, "damping ratio of the second-order valve model", min=0.0, max=10.0),
        parameter("sigma_meas", "m", 0.3e-6, "centroid noise per frame", min=1e-12, max=1e-3),
        parameter("q_position", "m^2/s", 1e-12, "velocity noise intensity on x", min=0.0, max=1.0),
        parameter("q_bias", "m^2/s", 1e-11, "random-walk intensity of the stagnation offset", min=0.0, max=1.0),
        parameter("strain_rate_min", "1/s", 0.5, "floor of e for scheduling", min=1e-6, max=1e4),
        # ---- actuator command ----
        parameter("bias_command", "V", 1.0, "command on both valves at delta = 0", min=-100.0, max=100.0),
        parameter("command_min", "V", 0.0, min=-100.0, max=100.0),
        parameter("command_max", "V", 2.0, min=-100.0, max=100.0),
        parameter("delta_max", "V", 2.0, "limit of the differential command", min=0.0, max=1e4),
        parameter("dual_bias", "V", 0.0, "command_differential at delta = 0 (dual valve centred)", min=-100.0, max=100.0),
        parameter("command_max_dual", "V", 10.0, "|command_differential| limit", min=0.0, max=100.0),
        # ---- laws ----
        parameter("pid_schedule", "", DEFAULT_PID_SCHEDULE, "[{strain_rate, kp, ki, kd}]", type="string"),
        parameter("lqr_x_ref", "m", 1e-6, "LQR: position deviation worth ...", min=1e-12, max=0.01),
        parameter("lqr_u_ref", "V", 0.5, "... this much command", min=1e-12, max=100.0),
        parameter("lqg_u_ref", "V", 0.0, "lqg: command weight; 0 = chosen per e against noise, "
                  "gain error and delta_max", min=0.0, max=100.0),
        parameter("lqg_schedule", "", [], "[{strain_rate, u_ref, q_bias, q_position}] from cosim "
                  "tune-controller (the filter's noise and the weight, log-interpolated in e)", type="string"),
        parameter("robust_schedule", "", [], "[{strain_rate, coefficients}] of the robust law (cosim "
                  "tune-controller --law robust; default: the tuning file's, at this frame rate)", type="string"),
        parameter("robust_q_bias", "m^2/s", 1e-9, "robust law: the tracker's offset random walk (b "
                  "absorbs the command's effect under a gain error, ~(0.3 x 3 um)^2 per frame at e T 0.75; "
                  "with q_bias 1e-11 the linear loop loses the track, COVARIANCE, at gain x0.7 and x1.3)",
                  min=1e-14, max=1e-5),
        parameter("robust_above", "1/s", 0.0, "scheduled law: the robust law at e >= this, the LQG below "
                  "(0 = the tuning file's robust_above at this frame rate)", min=0.0, max=1e5),
        parameter("gain_error", "", 0.3, "lqg weight choice: robust to plant gain x(1 +- this)", min=0.0, max=0.95),
        # ---- strain rate ----
        parameter("strain_rate_source", "", "input", "input | model (commanded flows through flow_model)",
                  type="string"),
        parameter("flow_model", "", {}, "ChipNetwork parameters of the commissioned chip model", type="string"),
        parameter("flow_model_gap", "m", 0.0, "both valves' gap at the bias command (commissioning)", min=0.0,
                  max=1e-3),
        parameter("flow_model_valve", "", {}, "MembraneValve parameters: the e model includes the valves at the bias",
                  type="string"),
        parameter("capture_eT", "", 0.0, "> 0: capture at the flow giving e T = this (model)", min=0.0, max=10.0),
        parameter("tuning", "", "", "YAML written by cosim tune-controller (overrides)", type="string"),
        # ---- tracker ----
        parameter("gate", "", 13.8, "chi2 gate (2 dof)", min=0.0, max=1e4),
        parameter("n_confirm", "", 3, "frames to confirm a track", min=1, max=1000),
        parameter("max_misses", "", 5, "consecutive missed frames before 'lost'", min=0, max=10000),
        parameter("sigma_lost", "m", 15e-6, "position sigma declaring 'lost'", min=0.0, max=1.0),
        parameter("fov_half_x", "m", 512 * 0.62e-6 / 2, "half field of view along x (thesis 4.4)", min=1e-6, max=5e-3),
        parameter("fov_half_y", "m", 480 * 0.62e-6 / 2, "half field of view along y", min=1e-6, max=5e-3),
        parameter("acquire_half_y", "m", 5e-3, "start the track only within this |y| (the saddle "
                  "model's range, ~25 um in the 100 um slot: tracker docstring; default: anywhere)",
                  min=1e-6, max=1e-2),
        parameter("reacquire_y", "", 1, "1: restart the tracker's y axis when only y fails the gate "
                  "(the arrival the saddle model does not describe: tracker docstring)", min=0, max=1),
        # ---- supervisor ----
        parameter("levels", "", [{"q": "2 uL/min", "hold": "2 s"}], "main-flow hold levels [{q, hold}]",
                  type="string"),
        parameter("level_scale", "", 1.0, "multiplies every level's q (a study sweeps the flow "
                  "with it: the levels are a list, not a key path)", min=0.0, max=1000.0),
        parameter("fill_time", "s", 0.5, min=0.0, max=1e5),
        parameter("q_cell_inject", "m^3/s", 0.6e-9 / 60, "cell pump during inject (thesis 5.2.2)", min=0.0, max=1e-6),
        parameter("inject_time", "s", 0.5, min=0.0, max=1e5),
        parameter("capture_radius", "m", 3e-6, min=0.0, max=1e-3),
        parameter("capture_timeout", "s", 10.0, min=0.0, max=1e5),
        parameter("hold_time", "s", 1.0, min=0.0, max=1e5),
        parameter("max_position_error", "m", 20e-6, min=0.0, max=1.0),
        parameter("saturation_frames", "", 10, min=1, max=1e6),
        parameter("stop_when_decided", "", 0, "1: end the run one frame after the supervisor is DONE "
                  "or LOST (a study's run is decided then)", min=0, max=1),
        # ---- inputs ----
        input("x_meas", "m"), input("y_meas", "m"), input("found", "", 0.0),
        input("t_meas", "s"), input("strain_rate", "1/s"), input("D_meas", "", 0.0),
        # ---- outputs (all from the state: no direct feedthrough) ----
        output("command_left", "V", 1.0), output("command_right", "V", 1.0),
        output("command_differential", "V", 0.0,
               "dual_bias + delta, clipped to +-command_max_dual: the ONE command of a "
               "components.valve.valves:DualValve (the delta of command_left - command_right)"),
        output("q_main_command", "m^3/s"), output("q_cell_command", "m^3/s"),
        output("phase", "", 0.0, "Phase code: 0 fill 1 inject 2 capture 3 hold 4 ramp 5 done 6 lost"),
        output("lost", "", 0.0), output("loss_reason", "", 0.0, "LossReason code"),
        output("loss_time", "s", -1.0), output("loss_strain_rate", "1/s", -1.0),
        output("capture_time", "s", -1.0), output("release", "", 0.0),
        output("x_est", "m"), output("y_est", "m"), output("xs_est", "m"), output("x_sigma", "m"),
        output("delta", "V"), output("saturated", ""), output("tracking", ""),
        output("level", ""), output("D_level", "", -1.0, "mean D so far at this level (-1 = none yet)"),
        output("highest_strain_rate_held", "1/s", 0.0, "highest estimated e of a level held for its whole hold"),
        output("strain_rate_est", "1/s", 0.0, "the e the laws use (estimate or input)"),
    )

    # ------------------------------------------------------------------------------
    def setup(self):
        p = self.p
        self.sample_period = 1.0 / p.frame_rate
        self._schedule = p.pid_schedule
        self._lqg_schedule = p.lqg_schedule
        self._robust_schedule = p.robust_schedule
        self._robust_above = p.robust_above
        if p.tuning:
            self._load_tuning(p.tuning)
        self._lqg_row = schedule_interpolator(self._lqg_schedule) if self._lqg_schedule else None
        if p.law not in ("pid", "lqr", "lqg", "robust", "scheduled", "off"):
            raise ParameterError("law", p.law, "must be pid, lqr, lqg, robust, scheduled or off")
        if p.law == "scheduled" and not self._robust_above > 0.0:
            raise ParameterError("robust_above", p.robust_above, f"the scheduled law needs the e of its switch "
                                 f"at {p.frame_rate:g} fps (parameter or the tuning file's robust_above)")
        self.robust = None
        if p.law in ("robust", "scheduled"):
            try:
                self.robust = RobustLaw(self._robust_schedule)
            except (TypeError, KeyError, ValueError) as exc:
                raise ParameterError("robust_schedule", str(self._robust_schedule)[:40],
                                     f"the robust law needs [{{strain_rate, coefficients}}] at {p.frame_rate:g} fps "
                                     f"(cosim tune-controller --law robust): {exc}") from None
        if p.strain_rate_source not in ("input", "model"):
            raise ParameterError("strain_rate_source", p.strain_rate_source, "must be input or model")
        self.e_model = None
        self._gap = None            # the model valves' gap G follows (quantised), None: the rows' own
        if p.strain_rate_source == "model" or p.capture_eT > 0.0:
            if not isinstance(p.flow_model, dict) or not p.flow_model:
                raise ParameterError("flow_model", p.flow_model, "the chip parameters are needed for the e model")
            self.e_model = (ValveChipStrainRateEstimator(p.flow_model, p.flow_model_valve, p.bias_command,
                                                         p.flow_model_gap)
                            if p.flow_model_valve else StrainRateEstimator(p.flow_model, p.flow_model_gap))
        if p.plant_gain == 0.0:
            raise ParameterError("plant_gain", 0.0, "must be nonzero (its sign is the valve's)")
        try:
            scheduled = gain_schedule(p.plant_gain_schedule, p.plant_gain)
            self._gain_at = functools.lru_cache(maxsize=64)(lambda e, gap: p.model_gain_factor * scheduled(e, gap))
        except ValueError as exc:
            raise ParameterError("plant_gain_schedule", p.plant_gain_schedule, str(exc)) from None
        if p.command_min >= p.command_max or not (p.command_min <= p.bias_command <= p.command_max):
            raise ParameterError("bias_command", p.bias_command, "needs command_min <= bias <= command_max")
        try:
            levels = [(q * p.level_scale, hold) for q, hold in parse_levels(p.levels)]
        except Exception as exc:  # noqa: BLE001
            raise ParameterError("levels", p.levels, f"cannot parse hold levels: {exc}") from exc
        if not levels:
            raise ParameterError("levels", p.levels, "at least one hold level")
        q_capture = None
        if p.capture_eT > 0.0:
            q_capture = min(levels[0][0], p.capture_eT / self.sample_period / self.e_model.per_flow)
        self.lags = actuator_stages(p.tau_valve, p.tau_hydraulic, p.valve_fn, p.valve_zeta)
        self._a_eq = actuator_equilibrium(self.lags).tolist()      # the lag states per volt held
        self.n_w = 1 + actuator_states(self.lags)
        tcfg = TrackerConfig(sigma_meas=p.sigma_meas, q_position=p.q_position, q_xs=p.q_bias,
                             gate=p.gate, n_confirm=int(p.n_confirm), max_misses=int(p.max_misses),
                             sigma_lost=p.sigma_lost, fov_half_x=p.fov_half_x, fov_half_y=p.fov_half_y,
                             acquire_half_y=p.acquire_half_y, reacquire_y=bool(p.reacquire_y))
        parts = [estimator_model(e, G, self.lags) for e, G in ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0))]
        self._x_parts = tuple((M[0], M[1] - M[0], M[2] - M[1]) for M in zip(*parts))
        self.tracker = SaddleTracker(tcfg, x_model=self._x_model, x_init=self._x_init, x_models=self._x_models)
        self.sup = Supervisor(SupervisorConfig(
            levels=levels, fill_time=p.fill_time, q_cell_inject=p.q_cell_inject,
            inject_time=p.inject_time, capture_radius=p.capture_radius, q_capture=q_capture,
            capture_timeout=p.capture_timeout, hold_time=p.hold_time,
            max_position_error=p.max_position_error, saturation_frames=int(p.saturation_frames)))
        self.history = [(-1e30, 0.0)]       # (t_start, delta) of the held commands
        self.integral = 0.0
        self.delta = 0.0
        self.saturated = False
        self.last_t_meas = -math.inf
        self._pending = None             # a look-ahead frame (see sample)
        self._y_frame = 0.0              # the position this frame shows (robust law)
        self._lqr_cache = {}
        self._lqg_cache = {}
        self.e_used = 0.0
        if self.e_model is not None:
            self.e_model.command(self.sup.q_main, self.sup.q_cell)
            if isinstance(self.e_model, ValveChipStrainRateEstimator):
                self.e_model.start()          # its operating point and Jacobian at the start flows
        self._out_index = [self.output_names().index(k) for k in _WRITTEN]
        self._write_outputs()

    def _load_tuning(self, path):
        f = Path(path)
        if not f.exists():                      # relative to the repository root
            f = Path(__file__).resolve().parents[2] / path
        if not f.exists():
            raise ParameterError("tuning", path, "tuning file not found (run cosim tune-controller)")
        data = yaml.load(f.read_text(), Loader=_SAFE_LOADER)
        ctrl = data.get("controller", data)
        if "pid_schedule" in ctrl:
            self._schedule = ctrl["pid_schedule"]
        tuned_T = float((data.get("design") or {}).get("frame_period", self.sample_period))
        if "lqg_schedule" in ctrl and math.isclose(tuned_T, self.sample_period, rel_tol=1e-3):
            self._lqg_schedule = ctrl["lqg_schedule"]      # designed for this frame period only
        robust = (ctrl.get("robust_schedules") or {}).get(f"{self.p.frame_rate:g}")
        if robust and not self.p.robust_schedule:
            self._robust_schedule = robust        # designed for this frame rate only
        above = (ctrl.get("robust_above") or {}).get(f"{self.p.frame_rate:g}")
        if above and not self.p.robust_above:
            self._robust_above = float(above)
        for key in ("lqr_x_ref", "lqr_u_ref"):
            if key in ctrl:
                setattr(self.p, key, float(ctrl[key]))

    # ---- the plant gain ----------------------------------------------------------
    def _gain(self, e):
        return self._gain_at(e, self._gap)

    def _follow_gap(self):
        """G follows the e model's valve gap (design_plant.gain_schedule), on a log grid of
        ``GAP_QUANTUM``; a new grid value drops the models and gains built with the old G."""
        h = getattr(self.e_model, "gap", None)
        if h is None or not h > 0.0:
            return
        hq = math.exp(GAP_QUANTUM * round(math.log(h) / GAP_QUANTUM))
        if hq != self._gap:
            self._gap = hq
            self._lqg_cache.clear()
            self._lqr_cache.clear()
            self.tracker.forget_models()

    # ---- the tracker's x-axis model ----------------------------------------------
    def _scheduled(self, e):
        """(u_ref, q_bias, q_position) of the lqg schedule at e, linear in log(e), clamped."""
        return self._lqg_row(e)

    def _x_model(self, e):
        A, B = estimator_model(e, self._gain(e), self.lags)
        n = A.shape[0]
        Qc = np.zeros((n, n))
        Qc[0, 0], Qc[n - 1, n - 1] = self._x_noise(e)
        return A, B, Qc

    def _x_noise(self, e) -> tuple[float, float]:
        """(q_position, q_bias) of the x model at e: the robust law's q_bias where it is in
        control, the lqg schedule's row where it has one, else the parameters."""
        q_bias, q_position = self.p.q_bias, self.p.q_position
        if self._robust_in_control(e):
            q_bias = self.p.robust_q_bias
        elif self.p.law in ("lqg", "scheduled") and self._lqg_schedule:
            _, q_bias, q_position = self._scheduled(e)
        return q_position, q_bias

    def _x_models(self, es):
        """:meth:`_x_model` stacked over the strain rates ``es`` (a block of the tracker's grid).
        estimator_model is bilinear in (e, e G): its A and B are M_0 + e M_e + (e G) M_eG with the
        parts taken from it at (e, G) = (0, 0), (1, 0), (1, 1) in setup (``_x_parts``); each entry
        is one of the products e, -(e G), -e or a constant, so the sum is the same number."""
        (A0, Ae, AeG), (B0, Be, BeG) = self._x_parts
        e = np.asarray(es, float)
        eG = e * np.array([self._gain(v) for v in es])
        A = A0 + e[:, None, None] * Ae + eG[:, None, None] * AeG
        B = B0 + e[:, None, None] * Be + eG[:, None, None] * BeG
        n = A.shape[1]
        Qc = np.zeros((len(e), n, n))
        Qc[:, 0, 0], Qc[:, n - 1, n - 1] = np.array([self._x_noise(v) for v in es]).T
        return A, B, Qc

    def _robust_in_control(self, e) -> bool:
        return self.p.law == "robust" or (self.p.law == "scheduled" and e >= self._robust_above)

    def _x_init(self, xm):
        n = self.n_w + 1
        x0 = np.zeros(n)
        x0[0] = xm
        x0[1:self.n_w] = actuator_equilibrium(self.lags) * self._delta_at(self.t)      # lags settled at the held command
        P0 = np.diag([self.p.sigma_meas ** 2] + [1e-8] * (self.n_w - 1) + [self.tracker.cfg.xs_sigma0 ** 2])
        return x0, P0

    # ---- command history ---------------------------------------------------------
    def _delta_at(self, t):
        for ts, d in reversed(self.history):
            if ts <= t + 1e-12:
                return d
        return 0.0

    def _segments(self, ta, tb):
        """[(duration, delta)] of the held commands on [ta, tb]."""
        h = self.history
        i = len(h)
        while i > 0 and h[i - 1][0] > ta:      # the commands that start after ta
            i -= 1
        starts = [ts for ts, _ in h[i:] if ts < tb] + [tb]
        segs = []
        t = ta
        for ts in starts:
            segs.append((ts - t, self._delta_at(t)))
            t = ts
        return segs

    # ---- laws ----------------------------------------------------------------------
    def _design(self, e, d):
        p = self.p
        return PlantDesign(strain_rate=e, frame_period=self.sample_period, latency=d,
                           plant_gain=self._gain(e), tau_valve=p.tau_valve,
                           tau_hydraulic=p.tau_hydraulic, valve_fn=p.valve_fn,
                           valve_zeta=p.valve_zeta, sigma_meas=p.sigma_meas,
                           q_position=p.q_position, q_bias=p.q_bias)

    def _lqr(self, e, d):
        T = self.sample_period
        design = self._design(e, d)
        m, dp = design.delay_split
        key = (round(math.log(e) / 0.02), m, round(dp / T, 2))
        hit = self._lqr_cache.get(key)
        if hit is None:
            # the rounded latency may split differently (dp/T rounding to 1 adds a whole
            # frame of delay): the buffer length must be the one K was designed with
            rounded = design.with_(latency=m * T + round(dp / T, 2) * T)
            K = lqr_gain(rounded, x_weight=1.0 / self.p.lqr_x_ref ** 2, u_weight=1.0 / self.p.lqr_u_ref ** 2)
            hit = (K, rounded.delay_split[0])
            if len(self._lqr_cache) > 200:
                self._lqr_cache.clear()
            self._lqr_cache[key] = hit
        return hit

    def _lqg(self, e):
        """(K_w [SI], u_ref, K_w's row as floats) of the predictor law at e (cached per 2 % of e,
        designed a block of ``LQG_KEYS`` keys at a time: :meth:`_design_lqg_keys`)."""
        key = round(math.log(e) / 0.02)
        hit = self._lqg_cache.get(key)
        if hit is None:
            self._design_lqg_keys(key)
            hit = self._lqg_cache[key]
        return hit

    def _design_lqg_keys(self, key: int) -> None:
        """The predictor law at the ``LQG_KEYS`` keys of key's block (16 % of e), each designed at
        its key's e (path-independent), their DAREs solved as one stack
        (:func:`components.control.predictor_gains.undelayed_gains`); the key alone where the
        weight is chosen per e (choose_lqg_weight: a search of its own per key)."""
        from components.control.tuning import choose_lqg_weight
        p = self.p
        if p.lqg_u_ref > 0.0 or self._lqg_schedule:
            b = key // LQG_KEYS
            keys = range(b * LQG_KEYS, (b + 1) * LQG_KEYS)
        else:
            keys = [key]
        designs, u_refs = [], []
        for k in keys:
            design = self._design(math.exp(k * 0.02), p.latency)
            u_ref = p.lqg_u_ref
            if u_ref <= 0.0 and self._lqg_schedule:
                u_ref = self._scheduled(design.strain_rate)[0]
            elif u_ref <= 0.0:
                u_ref = choose_lqg_weight(design, p.delta_max, x_ref=p.lqr_x_ref,
                                          gain_factors=(1.0 - p.gain_error, 1.0, 1.0 + p.gain_error))["u_ref"]
            designs.append(design.with_(plant_gain=design.plant_gain * 1e6))       # in um
            u_refs.append(u_ref)
        K = undelayed_gains(designs, 1.0 / (p.lqr_x_ref * 1e6) ** 2, [1.0 / u ** 2 for u in u_refs])
        K[:, 0, 0] *= 1e6                     # per um -> per m (the lag states are in V)
        if len(self._lqg_cache) > 400:
            self._lqg_cache.clear()
        for k, K_k, u_ref in zip(keys, K, u_refs):
            self._lqg_cache[k] = (K_k, u_ref, K_k[0].tolist())

    def _law(self, t, e):
        p, T = self.p, self.sample_period
        w = self.tracker.kx.x
        G = self._gain(e)
        x_hat, b_hat = w[0], w[-1]
        d = max(t - self.tracker.t, 0.0)
        if p.law == "pid":
            kp, ki, kd = interpolate_schedule(self._schedule, e)
            xs_hat = (G * w[self.n_w - 1] if self.lags else G * self._delta_at(self.tracker.t)) + b_hat
            v_hat = e * (x_hat - xs_hat)
            raw = (kp * x_hat + ki * e * self.integral + (kd / e) * v_hat) / G
            sat = _clip(raw, -p.delta_max, p.delta_max)
            self.integral += T * x_hat
            if ki > 0.0:    # back-calculation, tracking time 1/e
                self.integral += (T * e) * (sat - raw) * G / (ki * e)
            return raw, sat
        if self.robust is not None:      # its histories run every frame: they are the loop's (bumpless transfer)
            if self._robust_in_control(e):
                raw = self.robust.command(self._y_frame, e, G * self.history[-1][1]) / G
                return raw, _clip(raw, -p.delta_max, p.delta_max)
            self.robust.observe(self._y_frame, G * self.history[-1][1])     # the LQG's frame: no command formed
        if p.law in ("lqg", "scheduled"):
            k_row = self._lqg(e)[2]
            w_pred = self.tracker.kx.propagate(w, self._segments(self.tracker.t, t))
            u_eq = -w_pred[-1] / G          # on floats: K_w (w(t_k) - w_eq), w_eq = (0, a_eq u_eq)
            raw = u_eq - sum(k * (wp - we) for k, wp, we in zip(k_row, w_pred, [0.0] + [a * u_eq for a in self._a_eq]))
            return raw, _clip(raw, -p.delta_max, p.delta_max)
        K, m = self._lqr(e, d)
        buf = np.array([self._delta_at(t - (i + 1) * T + 1e-12) for i in range(m + 1)])
        z = np.concatenate([w[:self.n_w], buf])
        u_eq = -b_hat / G
        z_eq = np.concatenate([[0.0], actuator_equilibrium(self.lags) * u_eq, np.full(m + 1, u_eq)])
        raw = float(u_eq - K[0] @ (z - z_eq))
        return raw, _clip(raw, -p.delta_max, p.delta_max)

    # ---- one frame -----------------------------------------------------------------
    def sample(self, t_k, u):
        p, T = self.p, self.sample_period
        if p.stop_when_decided and self.sup.phase in (Phase.DONE, Phase.LOST):
            # the decision was written (and recorded) at the previous frame
            raise SimulationTerminated(self.name, t_k, f"supervisor {self.sup.phase.name}")
        xm, ym, found, tm, e_in, D = u.tolist()
        # A frame exposed after t_k can only be here through the Gauss-Seidel look-ahead
        # (the camera stepped first in this macro step and its latency ends inside it, e.g.
        # 1 ms latency at 1000 fps with a 1 ms step): keep it for the next sample, where it
        # is causal, and use the one kept last time.  Without this, a camera whose latency
        # equals the master step is never associated (the supervisor's NEVER_ARRIVED).
        pend, self._pending = self._pending, None
        if tm > t_k + 1e-9:
            if found > 0.5:
                self._pending = (xm, ym, tm, D)
            if pend is not None and pend[2] <= t_k + 1e-9:
                (xm, ym, tm, D), found = pend, 1.0
            else:
                found = 0.0
        if p.strain_rate_source == "model":
            e_in = self.e_model.advance(t_k)
            self._follow_gap()
        e = max(e_in, p.strain_rate_min)
        self.e_used = e_in
        tr = self.tracker
        new = found > 0.5 and tm > self.last_t_meas + 1e-6 * T and tm <= t_k + 1e-9
        if new:
            self.last_t_meas = tm
            t_exp = tm
        else:
            t_exp = t_k - p.latency
        if tr.kx is None or tr.t is None or t_exp >= tr.t:
            segs = self._segments(tr.t, t_exp) if tr.t is not None else None
            used = tr.step(t_exp, new, xm, ym, e, segs)
        else:
            used = False
        # the position this frame shows: the associated centroid, else the tracker's prediction
        self._y_frame = xm if used and new else (tr.kx.estimate(0) if tr.kx is not None else 0.0)
        raw = sat = 0.0
        law_on = self.sup.control_enabled and tr.active and tr.confirmed and p.law != "off"
        if law_on:
            raw, sat = self._law(t_k, e)
        self.saturated = abs(raw) > p.delta_max
        self.sup.step(t_k, tracker=tr, strain_rate=e_in, D_meas=D if found > 0.5 else None,
                      saturated=self.saturated, found=found > 0.5)
        if self.sup.phase == Phase.LOST:
            sat = 0.0
        applied = self._applied(sat)
        if self.robust is not None and law_on:       # the applied command enters the law's history
            self.robust.applied(self._gain(e) * applied)
        elif self.robust is not None:
            self.robust.reset()
        self.delta = sat
        if self.e_model is not None:
            self.e_model.command(self.sup.q_main, self.sup.q_cell)
        if applied != self.history[-1][1]:
            self.history.append((t_k, applied))
            if len(self.history) > 64:
                self.history = self.history[-64:]
        self._write_outputs()

    def _applied(self, delta):
        """The differential the actuator applies for the command delta.  Each valve's command is
        clipped to [command_min, command_max] after the law's +-delta_max: with the bias near a
        limit one valve stops there and the pair applies
        clip(bias + delta/2) - clip(bias - delta/2); the dual valve applies
        clip(dual_bias + delta, +-command_max_dual) - dual_bias.  The controller writes both
        commands; the actuator not connected has its range wide of +-delta_max around its bias in
        every assembly, so at most one clip is active.  This applied differential, not delta,
        enters the predictor's and the robust law's histories (delta itself where no clip is
        active)."""
        p = self.p
        b = p.bias_command
        if not (p.command_min <= b - 0.5 * abs(delta) and b + 0.5 * abs(delta) <= p.command_max):
            return (_clip(b + 0.5 * delta, p.command_min, p.command_max)
                    - _clip(b - 0.5 * delta, p.command_min, p.command_max))
        if abs(p.dual_bias + delta) > p.command_max_dual:
            return _clip(p.dual_bias + delta, -p.command_max_dual, p.command_max_dual) - p.dual_bias
        return delta

    def _write_outputs(self):
        p, s, tr = self.p, self.sup, self.tracker
        active = tr.kx is not None
        x_est, y_est = tr.position if active else (0.0, 0.0)
        xs_est = 0.0
        if active:
            kx = tr.kx
            G = self._gain(max(self.e_used, p.strain_rate_min))
            xs_est = float((G * kx.estimate(self.n_w - 1) if self.lags else G * self.history[-1][1]) + kx.estimate(-1))
        self.y[self._out_index] = (         # in the order of _WRITTEN
            _clip(p.bias_command + 0.5 * self.delta, p.command_min, p.command_max),
            _clip(p.bias_command - 0.5 * self.delta, p.command_min, p.command_max),
            _clip(p.dual_bias + self.delta, -p.command_max_dual, p.command_max_dual),
            s.q_main, s.q_cell, float(s.phase), float(s.phase == Phase.LOST), float(s.loss_reason),
            -1.0 if s.loss_time is None else s.loss_time,
            -1.0 if s.loss_strain_rate is None else s.loss_strain_rate,
            -1.0 if s.capture_time is None else s.capture_time,
            s.release, x_est, y_est, xs_est, tr.position_sigma if active else 0.0, self.delta,
            float(self.saturated), float(tr.active and tr.confirmed), float(s.level),
            s.D_level_mean if s.D_n else -1.0,     # -1: no D sample yet at this level
            s.highest_strain_rate_held, self.e_used)

    def _update_outputs(self):
        pass      # outputs are written at the sample instants (state only)


_WRITTEN = ("command_left", "command_right", "command_differential", "q_main_command", "q_cell_command",
            "phase", "lost", "loss_reason", "loss_time", "loss_strain_rate", "capture_time", "release",
            "x_est", "y_est", "xs_est", "x_sigma", "delta", "saturated", "tracking", "level", "D_level",
            "highest_strain_rate_held", "strain_rate_est")


def _clip(v: float, lo: float, hi: float) -> float:
    """float(np.clip(v, lo, hi)) for scalars, without numpy's per-call overhead."""
    return float(min(max(v, lo), hi))


__all__ = ["TrackerController", "LossReason", "Phase", "interpolate_schedule"]

"""``cosim size-actuator [--spec FILE] [--out DIR]``: voice-coil + drive sizing for the valve.

What it does
------------
1. Redoes the thesis's appendix H sizing with corrected inputs and prints thesis vs
   corrected numbers side by side:
   * membrane load = k_mem * stroke + p_gauge * A_tip with the *gauge* pressure (the
     thesis used 1e5 Pa absolute on 4.9 mm^2 -> 0.49 N, then 1 N / 10 N "for safety");
   * moving mass ~0.01 kg (section 5.4.2) instead of 0.6 kg (coil + payload here);
   * the triangular velocity profile of fig. H.1: moving D = 200 um in t1 + t3 = 10 ms
     needs v_max = 2 D / (t1 + t3) = 0.04 m/s and a = v_max / t1 = 8 m/s^2; eq. H.1-H.2
     wrote D / (2 * 0.01) = 0.01 m/s and 2 m/s^2 (a factor 4 low);
   * the hot resistance: copper at the 155 C rating (+51 %) plus the +12.5 % tolerance
     (the thesis took the tolerance as the cold-to-hot increase).
2. Evaluates each catalogue actuator (components/data/actuators.yaml) with the default
   drive (components/data/drive_tue_dacs.yaml; the constraints use the voltage-mode
   amplifier, no guide spring, the catalogue's own thermal resistance and moving mass;
   the technology model does not apply) against the constraints below, and reports
   for voltage and current drive the poles (time constants / resonance) and the gap change
   per DAC LSB.
3. Solves a CasADi/IPOPT NLP for the smallest-power actuator + drive.

By default (``two_way: true``) the spec is the one re-derived for a valve that pushes fluid
(issue 15; ``_two_way_terms``): resolution is chamber pressure per LSB, judged at the cell
through the linearised two-way plant; bandwidth is the displacement-flow bandwidth
c_fluid / m; heating is the holding force at the operating gap; the operating pressure is the
network's own.  ``two_way: false`` restores the one-way spec below (gap per LSB, a 95 Hz
second-order x/V bandwidth, the 50 Hz full-stroke cycle).

One-way NLP (SI)
----------------
Decision variables: force constant K_f, coil resistance R (25 C), coil mass m_c, amplifier
voltage gain G, and a guide/centring spring k_s in parallel with the membrane (without it
the bandwidth constraint is infeasible: the membrane alone gives sqrt(k_mem/m) ~ 5 Hz).
Derived: m = m_c + m_payload, k = k_mem + k_s, R_hot = R (1 + tol)(1 + alpha dT_rated),
L = tau_e R, c = 2 zeta sqrt(k m), R_th = R_th,ref (m_ref / m_c).
Technology model (fitted through the two catalogue actuators): K_f^2 / R <=
K_m,ref^2 (m_c / m_ref)^beta, beta = ln(Km2^2/Km1^2) / ln(m2/m1) ~ 1.95.
Constraints:
* stroke: the full DAC range reaches the closing force, G V_dac K_f / R_hot >= F_static;
* static force: F_static = k s + p_max A <= continuous force K_f I_cont, I_cont^2 R_hot
  R_th = dT_rated;
* peak force: m a_max + F_static <= K_f (G V_dac - K_f v_max) / R_hot;
* RMS force over the 50 Hz cycle (exact, sampled profile) <= continuous force;
* bandwidth: -3 dB of x/V (2nd order, L neglected: tau_e << 1/bandwidth) >= f_req =
  10 f_frame / (2 pi) (the brief's rule: actuator bandwidth a decade above a crossover of
  f_frame / (2 pi) rad/s-equivalent; 95 Hz at 60 fps);
* resolution: gap change per DAC LSB G LSB K_f / (R k) <= dx_LSB (0.5 um);
* voltage / current limits: G V_dac <= V_amp, G V_dac / R <= I_amp.
Objective: RMS coil power over the cycle P = R_hot (F_rms / K_f)^2 plus a tiny
regulariser on log R (the K_f - R - G scaling is otherwise degenerate at fixed K_m).
Results go to stdout and to ``--out`` (report.txt, summary.json, size_actuator.png).
"""
from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np
import yaml

from components.valve.membrane import Membrane
from components.valve.voice_coil import ALPHA_CU, T_REF, Actuator, load_catalogue, load_drive

TWO_PI = 2 * math.pi


@dataclass
class Spec:
    """Sizing requirements (SI).  Any field can be overridden by --spec FILE (YAML)."""

    gap_open: float = 200e-6          # h0, section 4.3.1
    gap_min: float = 2e-6             # leak gap (valves.py)
    p_gauge_max: float = 100.0        # Pa: design gauge pressure (50x the 2 Pa of appendix G)
    p_gauge_operating: float = 2.0    # Pa: appendix G pressure drop over the open valve
    stroke_cycle: float = 200e-6      # D, appendix H
    t_accel: float = 5e-3             # t1 = t3, appendix H (50 Hz up and down)
    frame_rate: float = 60.0          # fps, section 4.3.6
    bandwidth_factor: float = 10.0    # f_req = factor * frame_rate / (2 pi)
    dx_per_lsb_max: float = 0.5e-6    # m per LSB (one-way criterion, two_way: false)
    two_way: bool = True              # judge by chamber pressure per LSB (the valve pushes fluid)
    dxs_per_lsb_max: float = 0.1e-6   # m of stagnation point per LSB at the cell (sigma_meas 0.3 um / 3)
    dual: bool = False                # the linear dual valve of fig. 5.27 (one coil, two membranes)
    gap_operating: float = 30e-6      # m, the hold_and_ramp bias gap (100 um chip, 0.5 uL/min)
    payload_mass: float = 2.5e-3      # kg: tip, screws, nipple (0.01 kg - LA08 coil)
    damping_ratio: float = 0.05
    tau_e: float = 100e-6             # s, assumed electrical time constant
    ambient: float = T_REF
    v_amp_max: float = 17.0           # V, amplifier limit (drive file)
    i_amp_max: float = 5.33           # A
    reg_weight: float = 1e-4
    R_nominal: float = 4.0
    spring_allowed: bool = True
    membrane: dict = field(default_factory=dict)

    @property
    def stroke(self) -> float:
        return self.gap_open - self.gap_min

    @property
    def v_max(self) -> float:
        return 2 * self.stroke_cycle / (2 * self.t_accel)

    @property
    def a_max(self) -> float:
        return self.v_max / self.t_accel

    @property
    def f_req(self) -> float:
        return self.bandwidth_factor * self.frame_rate / TWO_PI


def load_spec(path: str | None) -> Spec:
    spec = Spec()
    if path:
        d = yaml.safe_load(Path(path).read_text()) or {}
        names = {f.name for f in fields(Spec)}
        for k, v in d.items():
            if k not in names:
                raise SystemExit(f"size-actuator: unknown spec key '{k}' (known: {sorted(names)})")
            setattr(spec, k, type(getattr(spec, k))(v) if not isinstance(getattr(spec, k), dict) else v)
    return spec


# ---------------------------------------------------------------------------------------
# cycle and constraints (generic in numpy / casadi through `ops`)
# ---------------------------------------------------------------------------------------
def cycle_profile(spec: Spec, n: int = 400):
    """Position and acceleration over one 50 Hz up/down cycle of the triangular profile."""
    t1, D = spec.t_accel, spec.stroke_cycle
    a = 4 * D / (2 * t1) ** 2
    T = 4 * t1
    t = (np.arange(n) + 0.5) * T / n
    tau = np.mod(t, 2 * t1)
    up = t < 2 * t1
    x_move = np.where(tau < t1, 0.5 * a * tau ** 2, D - 0.5 * a * (2 * t1 - tau) ** 2)
    acc_move = np.where(tau < t1, a, -a)
    x = np.where(up, x_move, D - x_move)
    acc = np.where(up, acc_move, -acc_move)
    return x, acc


def thermal_ref(cat: dict[str, Actuator]):
    a1, a2 = cat["LA08-10-000A"], cat["A12-17-000A"]
    beta = math.log(a2.motor_constant ** 2 / a1.motor_constant ** 2) / math.log(a2.coil_mass / a1.coil_mass)
    return dict(Km2_ref=a1.motor_constant ** 2, m_ref=a1.coil_mass, beta=beta,
                Rth_ref=a1.thermal_resistance, T_max=a1.max_coil_temperature, tol=a1.resistance_tolerance)


def constraint_terms(Kf, R, m_c, G, k_s, spec: Spec, k_mem, area, drive, ref, ops, Rth=None, m=None,
                     plant=None):
    """Named constraints g <= 0 (scaled) and the derived quantities; ops = numpy or casadi.

    ``plant`` (two-way spec): dict with ``dp_lsb_max`` (Pa of chamber pressure per LSB) and
    ``c_fluid`` (N s/m), see :func:`two_way_plant`.
    """
    if spec.two_way and plant is not None:
        return _two_way_terms(Kf, R, m_c, G, k_s, spec, k_mem, area, drive, ref, ops, Rth, m, plant)
    sqrt = ops.sqrt
    m = m_c + spec.payload_mass if m is None else m
    k = k_mem + k_s
    R_hot = R * (1 + ref["tol"]) * (1 + ALPHA_CU * (ref["T_max"] - T_REF))
    Rth = ref["Rth_ref"] * ref["m_ref"] / m_c if Rth is None else Rth
    dT = ref["T_max"] - spec.ambient
    I_cont = sqrt(dT / (Rth * R_hot))
    F_cont = Kf * I_cont
    F_static = k * spec.stroke + spec.p_gauge_max * area
    V_full = G * drive.v_max
    F_peak_avail = Kf * (V_full - Kf * spec.v_max) / R_hot
    F_peak = m * spec.a_max + F_static
    xs, acc = cycle_profile(spec)
    F_cycle = [m * float(a_) + k * float(x_) + spec.p_gauge_max * area for x_, a_ in zip(xs, acc)]
    F_rms = sqrt(sum(f * f for f in F_cycle) / len(F_cycle))
    c = 2 * spec.damping_ratio * sqrt(k * m)
    wn = sqrt(k / m)
    zeta = (c + Kf * Kf / R) / (2 * sqrt(k * m))
    s = 1 - 2 * zeta * zeta
    w_bw = wn * sqrt(s + sqrt(s * s + 1))
    dx_lsb = G * drive.lsb * Kf / (R * k)
    g = {
        "stroke (full DAC closes)": 1 - (V_full * Kf / R_hot) / F_static,
        "static force <= continuous": F_static / F_cont - 1,
        "peak force": F_peak / F_peak_avail - 1,
        "RMS force <= continuous": F_rms / F_cont - 1,
        "bandwidth": 1 - w_bw / (TWO_PI * spec.f_req),
        "resolution per LSB": dx_lsb / spec.dx_per_lsb_max - 1,
        "voltage limit": V_full / spec.v_amp_max - 1,
        "current limit": V_full / R / spec.i_amp_max - 1,
    }
    info = dict(m=m, k=k, R_hot=R_hot, I_cont=I_cont, F_cont=F_cont, F_static=F_static,
                F_peak=F_peak, F_peak_avail=F_peak_avail, F_rms=F_rms, f_bw=w_bw / TWO_PI,
                dx_lsb=dx_lsb, P_rms=R_hot * (F_rms / Kf) ** 2, zeta=zeta, f_n=wn / TWO_PI)
    return g, info


def _two_way_terms(Kf, R, m_c, G, k_s, spec, k_mem, area, drive, ref, ops, Rth, m, plant):
    """The spec re-derived for a valve that pushes fluid (issue 15; plant_response.py).

    A force step dF on the tip is met by the fluid within m / c_fluid (~40 us): the tip
    moves at dF / c_fluid and the chamber pressure steps by dF / A_p, which is what moves the
    stagnation point (a plateau from k / c_fluid to c_fluid / m).  Hence
    * resolution: chamber pressure per DAC LSB, G LSB K_f / (R A_p) <= dp_lsb_max (from the
      cell: dxs_per_lsb_max over the network's x_s per chamber pascal);
    * displacement-flow bandwidth: min(c_fluid / m, 1 / tau_e) >= 2 pi f_req;
    * heating: the force that holds the operating gap, k (h0 - h_op) + p_op A_p, against
      the continuous force (the 50 Hz full-stroke cycle of appendix H would take
      c_fluid v ~ 10 N: a valve that pushes fluid must not be cycled);
    * the full DAC range still closes the valve against p_gauge_max; amplifier limits.
    Objective (solve_nlp): the smallest coil mass, plus the holding power R_hot (F_hold / K_f)^2.

    Dual valve (``spec.dual``, fig. 5.27; components.valve.valves:DualValve): one coil carries
    both membranes, x opens one gap as it closes the other, so k = 2 k_mem + k_s, both
    chambers damp it (c_fluid doubled), the moving mass carries two tips (payload doubled,
    ASSUMED), the centre needs no force (mirror-symmetric chambers: F_hold = 0), closing one
    side takes k (h_op - h_min) + p_max A_p from the centre, and a force step splits over the
    two chambers, +-dF / (2 A_p) each, moving x_s by 2 (dF / 2 A_p) dxs/dp: per LSB the same x_s
    as one LSB on one of two valves.  ``dp_lsb`` is then per chamber and the resolution
    constraint is on x_s per LSB.
    """
    sqrt = ops.sqrt
    n_mem = 2 if spec.dual else 1
    m = m_c + n_mem * spec.payload_mass if m is None else m + (n_mem - 1) * spec.payload_mass
    k = n_mem * k_mem + k_s
    R_hot = R * (1 + ref["tol"]) * (1 + ALPHA_CU * (ref["T_max"] - T_REF))
    Rth = ref["Rth_ref"] * ref["m_ref"] / m_c if Rth is None else Rth
    I_cont = sqrt((ref["T_max"] - spec.ambient) / (Rth * R_hot))
    F_cont = Kf * I_cont
    if spec.dual:
        F_static = k * (spec.gap_operating - spec.gap_min) + spec.p_gauge_max * area
        F_hold = 0.0
    else:
        F_static = k * spec.stroke + spec.p_gauge_max * area
        F_hold = k * (spec.gap_open - spec.gap_operating) + spec.p_gauge_operating * area
    V_full = G * drive.v_max
    dp_lsb = G * drive.lsb * Kf / (n_mem * R * area)
    dxs_lsb = n_mem * dp_lsb * plant["dxs_per_pa"]
    w_hi = n_mem * plant["c_fluid"] / m
    g = {
        "stroke (full DAC closes)": 1 - (V_full * Kf / R_hot) / F_static,
        "static force <= continuous": F_static / F_cont - 1,
        "holding force <= continuous": F_hold / F_cont - 1,
        "displacement-flow bandwidth": 1 - w_hi / (TWO_PI * spec.f_req),
        "electrical bandwidth": spec.tau_e * TWO_PI * spec.f_req - 1,
        "chamber pressure per LSB": dxs_lsb / spec.dxs_per_lsb_max - 1,
        "voltage limit": V_full / spec.v_amp_max - 1,
        "current limit": V_full / R / spec.i_amp_max - 1,
    }
    if spec.dual:
        del g["holding force <= continuous"]        # nothing to hold at the centre
    info = dict(m=m, k=k, R_hot=R_hot, I_cont=I_cont, F_cont=F_cont, F_static=F_static, F_hold=F_hold,
                dp_lsb=dp_lsb, dxs_lsb=dxs_lsb, f_hi=w_hi / TWO_PI,
                P_rms=R_hot * (F_hold / Kf) ** 2, dx_lsb=G * drive.lsb * Kf / (R * k))
    return g, info


def two_way_plant(spec: Spec) -> dict:
    """Network quantities of the two-way spec, computed from the models (not pasted).

    * p_operating: gauge pressure before the open valve at the thesis's operating point
      (500 um chip, 15 uL/min per outlet, 200 um gaps; appendix G says 2.0 Pa);
    * dxs_per_pa: stagnation point per pascal of ONE valve's chamber pressure on the plateau
      (10 Hz) of the linearised two-way plant at the hold_and_ramp point (100 um, 0.5 uL/min,
      30 um gaps): the differential FRF's |x_s| / |p_chamber_left| / 2;
    * c_fluid = A_p^2 R_chamber there; dp_lsb_max = dxs_per_lsb_max / dxs_per_pa.
    """
    from components.fluidics.chip import ChipNetwork
    from components.valve.plant_response import SIZED_VALVE, linearise

    chip = ChipNetwork("chip", width=500e-6)
    chip.set_inputs({"q_main": 30e-9 / 60})
    chip.do_step(0.0, 1e3)
    p_op = chip.get_output("p_valve_left")
    plant = linearise({"width": 100e-6}, SIZED_VALVE, two_way=True)
    H = plant.frequency_response([10.0])[0]
    dxs_per_pa = abs(H[0]) / abs(H[1]) / 2.0
    return dict(p_operating=float(p_op), p_chamber_operating=float(chip.get_output("p_chamber_left")),
                dxs_per_pa=float(dxs_per_pa), c_fluid=float(plant.operating["fluid_damping"]),
                gap=float(plant.operating["gap_left"]), dp_lsb_max=float(spec.dxs_per_lsb_max / dxs_per_pa))


class _NP:
    sqrt = staticmethod(np.sqrt)


# ---------------------------------------------------------------------------------------
# catalogue analysis: poles and per-LSB gap change
# ---------------------------------------------------------------------------------------
def actuator_dynamics(act: Actuator, k_mem, drive_v, drive_i, zeta=0.05, m=None):
    """Poles and static sensitivities of the valve with this actuator, both drive modes."""
    m = act.moving_mass if m is None else m
    L, R, Kf = act.inductance, act.resistance, act.force_constant
    c = 2 * zeta * math.sqrt(k_mem * m)
    # voltage mode: (L s + R)(m s^2 + c s + k) + Kf^2 s
    den_v = np.polyadd(np.polymul([L, R], [m, c, k_mem]), [Kf * Kf, 0.0])
    Kp, Ki = drive_i.loop_gain(L, R)          # PI current loop, see voice_coil.py
    den_i = np.polyadd(np.polymul([L, R + Kp, Ki], [m, c, k_mem]), [Kf * Kf, 0.0, 0.0])
    num_i = np.polymul([drive_i.transconductance * Kf], [Kp, Ki])
    out = {}
    for mode, den, num in (("voltage", den_v, [drive_v.voltage_gain * Kf]), ("current", den_i, num_i)):
        poles = np.roots(den)
        static = num[-1] / den[-1]             # x per DAC volt (DC gain)
        osc = [p for p in poles if abs(p.imag) > 1e-9 * abs(p)]
        real = sorted([-1.0 / p.real for p in poles if abs(p.imag) <= 1e-9 * abs(p)], reverse=True)
        d = dict(poles=[complex(p) for p in poles], time_constants=real,
                 dx_per_lsb=static * drive_v.lsb)
        if osc:
            p = osc[0]
            d["resonance_hz"] = abs(p) / TWO_PI
            d["resonance_zeta"] = -p.real / abs(p)
        d["lsb_open_to_closed"] = 198e-6 / (static * drive_v.lsb)
        out[mode] = d
    return out


def fmt_dyn(d):
    parts = []
    if "resonance_hz" in d:
        parts.append(f"resonance {d['resonance_hz']:.3g} Hz (zeta {d['resonance_zeta']:.3g})")
    if d["time_constants"]:
        parts.append("time constants " + ", ".join(f"{tc:.3g} s" for tc in d["time_constants"]))
    return "; ".join(parts)


# ---------------------------------------------------------------------------------------
# the NLP
# ---------------------------------------------------------------------------------------
def solve_nlp(spec: Spec, k_mem, area, drive, ref, verbose=False, plant=None):
    import casadi as ca
    opti = ca.Opti()
    lKf, lR, lm, lG = opti.variable(), opti.variable(), opti.variable(), opti.variable()
    ks = opti.variable()
    Kf, R, m_c, G = ca.exp(lKf), ca.exp(lR), ca.exp(lm), ca.exp(lG)
    k_s = ks * 100.0
    g, info = constraint_terms(Kf, R, m_c, G, k_s, spec, k_mem, area, drive, ref, ca, plant=plant)
    for name, gj in g.items():
        if isinstance(gj, float):      # fixed by the spec (electrical bandwidth): reported, not a constraint
            continue
        opti.subject_to(gj <= 0)
    # technology model: K_m^2 <= Km2_ref (m_c / m_ref)^beta
    opti.subject_to(2 * lKf - lR <= math.log(ref["Km2_ref"]) + ref["beta"] * (lm - math.log(ref["m_ref"])))
    opti.subject_to(opti.bounded(math.log(1e-3), lm, math.log(0.2)))
    opti.subject_to(opti.bounded(math.log(0.05), lR, math.log(100.0)))
    opti.subject_to(opti.bounded(math.log(1e-3), lKf, math.log(100.0)))
    opti.subject_to(opti.bounded(math.log(1e-5), lG, math.log(10.0)))
    if spec.spring_allowed:
        opti.subject_to(opti.bounded(0.0, ks, 1e3))
    else:
        opti.subject_to(ks == 0)
    # two-way: the holding power is microwatts, so the smallest coil (log m_c) is sought,
    # power (per mW) still counted; one-way: the RMS power of the 50 Hz cycle
    cost = lm + info["P_rms"] / 1e-3 if "dp_lsb" in info else info["P_rms"]
    opti.minimize(cost + spec.reg_weight * (lR - math.log(spec.R_nominal)) ** 2)
    a = load_catalogue()["LA08-10-000A"]
    opti.set_initial(lKf, math.log(a.force_constant))
    opti.set_initial(lR, math.log(a.resistance))
    opti.set_initial(lm, math.log(a.coil_mass))
    opti.set_initial(lG, math.log(0.01))
    opti.set_initial(ks, 5.0)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 5 if verbose else 0, "tol": 1e-10,
                                                  "constr_viol_tol": 1e-10, "max_iter": 500,
                                                  "sb": "yes"})
    try:
        sol = opti.solve()
        ok = True
        val = sol.value
    except RuntimeError:
        ok = False
        val = opti.debug.value
    x = dict(Kf=float(np.exp(val(lKf))), R=float(np.exp(val(lR))), m_c=float(np.exp(val(lm))),
             G=float(np.exp(val(lG))), k_s=float(val(ks) * 100.0))
    return ok, x


def evaluate_design(x, spec, k_mem, area, drive, ref, plant=None):
    g, info = constraint_terms(x["Kf"], x["R"], x["m_c"], x["G"], x["k_s"], spec, k_mem, area,
                               drive, ref, _NP, plant=plant)
    tech = (x["Kf"] ** 2 / x["R"]) / (ref["Km2_ref"] * (x["m_c"] / ref["m_ref"]) ** ref["beta"]) - 1
    g = {k: float(v) for k, v in g.items()}
    g["technology (K_m vs coil mass)"] = float(tech)
    return g, {k: float(v) for k, v in info.items()}


def evaluate_catalogue(act: Actuator, spec, k_mem, area, drive, ref, plant=None, k_s=0.0, G=None):
    g, info = constraint_terms(act.force_constant, act.resistance, act.coil_mass,
                               drive.voltage_gain if G is None else G, k_s, spec, k_mem, area, drive, ref, _NP,
                               Rth=act.thermal_resistance, m=act.moving_mass, plant=plant)
    return {k: float(v) for k, v in g.items()}, {k: float(v) for k, v in info.items()}


# ---------------------------------------------------------------------------------------
# appendix H redone
# ---------------------------------------------------------------------------------------
def appendix_h(act: Actuator, spec: Spec, k_mem, area, thesis_load, thesis_load_safety):
    m_th, a_th, v_th = 0.6 + act.coil_mass, 2.0, 0.01
    F_peak_th = m_th * a_th + thesis_load_safety
    v_c_th = act.max_voltage - act.force_constant * v_th - 1 - 1
    F_max_th = act.force_constant * v_c_th / (act.resistance * 1.125)
    m = act.moving_mass
    F_load = k_mem * spec.stroke_cycle + spec.p_gauge_max * area
    F_load_op = k_mem * spec.stroke_cycle + spec.p_gauge_operating * area
    F_a = m * spec.a_max
    R_hot = act.resistance_at(act.max_coil_temperature, act.resistance_tolerance)
    v_c = act.max_voltage - act.force_constant * spec.v_max - 1.0
    F_max = act.force_constant * v_c / R_hot
    return dict(thesis=dict(F_load=thesis_load, F_load_with_safety=thesis_load_safety, mass=m_th,
                            v_max=v_th, a_max=a_th, F_peak=F_peak_th, R_hot=act.resistance * 1.125,
                            F_max=F_max_th),
                corrected=dict(F_load_operating=F_load_op, F_load_design=F_load, mass=m,
                               v_max=spec.v_max, a_max=spec.a_max, F_peak=F_a + F_load,
                               R_hot=R_hot, F_max=F_max, overdesign=F_max / (F_a + F_load)))


# ---------------------------------------------------------------------------------------
# CLI
# ---------------------------------------------------------------------------------------
def run(args) -> int:
    spec = load_spec(getattr(args, "spec", None))
    out = Path(getattr(args, "out", None) or "results/size-actuator")
    out.mkdir(parents=True, exist_ok=True)
    mem = Membrane(**spec.membrane)
    k_mem, area = mem.stiffness, mem.tip_area
    cat = load_catalogue()
    drive_v = load_drive(mode="voltage")
    drive_i = load_drive(mode="current")
    ref = thermal_ref(cat)
    plant = two_way_plant(spec) if spec.two_way else None
    if plant is not None:
        spec.p_gauge_operating = plant["p_operating"]
    lines = []
    P = lines.append
    P("size-actuator: voice-coil sizing for the cross-slot membrane valve"
      + (" (the linear DUAL valve of fig. 5.27: one coil, two membranes)" if spec.dual else ""))
    P("=" * 72)
    P(f"membrane: k_mem = {k_mem:.4g} N/m (eq. 4.4-4.8, l = {mem.span*1e3:g} mm, b = {mem.width*1e3:g} mm,"
      f" tip {mem.tip*1e3:g} mm); F(200 um) = {k_mem*200e-6*1e3:.3g} mN (thesis 3.3 mN)")
    P(f"pressure force: gauge {spec.p_gauge_operating:g} Pa x {area*1e6:.3g} mm^2 = {spec.p_gauge_operating*area*1e6:.3g} uN"
      f" (design {spec.p_gauge_max:g} Pa: {spec.p_gauge_max*area*1e3:.3g} mN); thesis: 1e5 Pa abs x 4.9 mm^2 = 0.49 N")
    P(f"DAC: {drive_v.bits} bit over {drive_v.v_min:g}..{drive_v.v_max:g} V, LSB = {drive_v.lsb*1e3:.4g} mV, "
      f"{drive_v.update_rate:g} Hz; amplifier {drive_v.voltage_gain:g} V/V (voltage) or {drive_i.transconductance:g} A/V"
      f" (current, loop {drive_i.current_loop_bandwidth:g} Hz)")
    P(f"cycle (fig. H.1): D = {spec.stroke_cycle*1e6:g} um, t1 = t3 = {spec.t_accel*1e3:g} ms -> v_max = "
      f"{spec.v_max:.3g} m/s, a = {spec.a_max:.3g} m/s^2 (thesis eq. H.1-H.2: 0.01 m/s, 2 m/s^2)")
    P(f"bandwidth required: {spec.bandwidth_factor:g} x {spec.frame_rate:g} fps / 2pi = {spec.f_req:.3g} Hz")
    if plant is not None:
        P(f"two-way spec (the valve pushes fluid, components/valve/plant_response.py): operating gauge pressure "
          f"before the open valve {plant['p_operating']:.3g} Pa (500 um chip, 15 uL/min per outlet; appendix G 2.0 Pa),"
          f" chamber {plant['p_chamber_operating']:.3g} Pa")
        P(f"    at the hold_and_ramp point ({plant['gap']*1e6:.3g} um gaps, 100 um, 0.5 uL/min): x_s moves "
          f"{plant['dxs_per_pa']*1e6:.3g} um per Pa of one chamber's pressure (10 Hz plateau), fluid damping "
          f"A_p^2 R = {plant['c_fluid']:.3g} N s/m")
        P(f"    required: <= {spec.dxs_per_lsb_max*1e6:g} um of x_s per LSB -> chamber pressure per LSB <= "
          f"{plant['dp_lsb_max']*1e3:.3g} mPa ({plant['dp_lsb_max']/plant['p_operating']*100:.2g} % of the valve's "
          f"{plant['p_operating']:.3g} Pa), i.e. force per LSB <= {plant['dp_lsb_max']*area*1e6:.3g} uN")
    P("")
    P("Appendix H redone (thesis -> corrected)")
    P("-" * 72)
    summary = {"k_mem": k_mem, "pressure_area": area, "lsb": drive_v.lsb, "actuators": {}}
    for name, (ld, lds) in {"LA08-10-000A": (0.523, 1.0), "A12-17-000A": (5.36, 10.0)}.items():
        act = cat[name]
        h = appendix_h(act, spec, k_mem, area, ld, lds)
        th, co = h["thesis"], h["corrected"]
        P(f"{name}: load {th['F_load']:.3g} N (+safety {th['F_load_with_safety']:g} N) -> "
          f"{co['F_load_operating']*1e3:.3g} mN at {spec.p_gauge_operating:g} Pa, {co['F_load_design']*1e3:.3g} mN at "
          f"{spec.p_gauge_max:g} Pa")
        P(f"    moving mass {th['mass']:.3g} -> {co['mass']:.3g} kg; peak force {th['F_peak']:.3g} N -> "
          f"{co['F_peak']*1e3:.3g} mN; available {th['F_max']:.3g} N (R_hot {th['R_hot']:.3g} ohm) -> "
          f"{co['F_max']:.3g} N (R_hot {co['R_hot']:.3g} ohm at 155 C + tol): {co['overdesign']:.0f}x too strong")
        summary["actuators"][name] = {"appendix_h": h}
    P("")
    P("Catalogue actuators with the default drive (gap per LSB: static, from the open gap)")
    P("-" * 72)
    for name, act in cat.items():
        dyn = actuator_dynamics(act, k_mem, drive_v, drive_i, spec.damping_ratio)
        g, info = evaluate_catalogue(act, spec, k_mem, area, drive_v, ref, plant)
        passed = [k for k, v in g.items() if v <= 1e-9]
        failed = [k for k, v in g.items() if v > 1e-9]
        P(f"{name}: K_f {act.force_constant:g} N/A, R {act.resistance:g} ohm, L {act.inductance*1e3:.3g} mH, "
          f"m {act.moving_mass*1e3:.3g} g")
        for mode in ("voltage", "current"):
            d = dyn[mode]
            P(f"    {mode:7s} drive: {fmt_dyn(d)}")
            P(f"                   gap change per LSB {d['dx_per_lsb']*1e6:.4g} um; open->closed in "
              f"{d['lsb_open_to_closed']:.3g} LSB")
        P(f"    constraints: PASS {passed}")
        P(f"                 FAIL {failed}  -> {'passes' if not failed else 'does not pass'}")
        P("    " + _info_line(info))
        summary["actuators"][name].update({
            "dynamics": {m: {k: (v if not isinstance(v, list) else [str(x) for x in v])
                             for k, v in d.items()} for m, d in dyn.items()},
            "constraints": g, "passes": not failed, "info": info})
    if plant is not None:
        from dataclasses import replace as _replace
        from components.valve.plant_response import SIZED_VALVE as sv, TWO_WAY_SIZED_VALVE
        sized = _replace(cat["A12-17-000A"], name="sized (hold_and_ramp)", force_constant=sv["force_constant"],
                         resistance=sv["resistance"], inductance=sv["inductance"], moving_mass=sv["moving_mass"])

        def judge(coil, G, k_s, detail):
            g, info = evaluate_catalogue(coil, spec, k_mem, area, drive_v, ref, plant, k_s=k_s, G=G)
            failed = [k for k, v in g.items() if v > 1e-9]
            P(f"{coil.name}: K_f {coil.force_constant:g} N/A, R {coil.resistance:g} ohm, G {G:g} V/V, {detail}")
            P(f"    constraints: FAIL {failed}  -> {'passes' if not failed else 'does not pass'}")
            P("    " + _info_line(info))
            summary["actuators"][coil.name] = {"constraints": g, "passes": not failed, "info": info}

        judge(sized, sv["amplifier_gain"], sv["guide_spring"], f"k_s {sv['guide_spring']:g} N/m (the one-way NLP's answer)")
        tw = TWO_WAY_SIZED_VALVE
        coil = _replace(cat["A12-17-000A"], name="two-way sized (hold_and_ramp, hold_and_ramp_dual)",
                        force_constant=tw["force_constant"], resistance=tw["resistance"],
                        inductance=tw["inductance"], moving_mass=tw["moving_mass"])
        judge(coil, tw["amplifier_gain"], 0.0, f"m {coil.moving_mass*1e3:.3g} g, no guide spring")
        summary["two_way_plant"] = plant
    P("")
    P("NLP (CasADi/IPOPT): " + ("smallest coil (+ holding power)" if plant is not None else "minimise RMS coil power")
      + " subject to the constraints")
    P("-" * 72)
    for allowed in (False, True):
        spec.spring_allowed = allowed
        ok, x = solve_nlp(spec, k_mem, area, drive_v, ref, plant=plant)
        g, info = evaluate_design(x, spec, k_mem, area, drive_v, ref, plant)
        worst = max(g.values())
        label = "with guide spring k_s" if allowed else "membrane only (k_s = 0)"
        P(f"{label}: solver {'converged' if ok else 'FAILED / infeasible'}; max constraint "
          f"{worst:+.2e} ({'all satisfied' if worst <= 1e-6 else 'violated'})")
        if ok or allowed:
            P(f"    K_f {x['Kf']:.4g} N/A, R {x['R']:.4g} ohm, m_coil {x['m_c']*1e3:.4g} g, G {x['G']:.4g} V/V,"
              f" k_s {x['k_s']:.4g} N/m")
            P("    " + _info_line(info))
            P("    constraints (g <= 0): " + ", ".join(f"{k}: {v:+.2e}" for k, v in g.items()))
        summary["nlp_spring" if allowed else "nlp_membrane_only"] = dict(converged=ok, x=x, constraints=g, info=info)
    text = "\n".join(lines)
    print(text)
    (out / "report.txt").write_text(text + "\n")
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    try:
        _plot(out / "size_actuator.png", cat, k_mem, drive_v, drive_i, spec)
    except Exception as e:  # plotting is optional
        print(f"(plot skipped: {e})")
    print(f"\nwritten: {out/'report.txt'}, {out/'summary.json'}, {out/'size_actuator.png'}")
    return 0


def _info_line(info) -> str:
    if "dp_lsb" in info:       # two-way spec
        return (f"holding {info['F_hold']*1e3:.3g} mN ({info['P_rms']*1e3:.3g} mW), closing {info['F_static']*1e3:.3g} mN, "
                f"F_cont {info['F_cont']:.3g} N; per LSB: chamber {info['dp_lsb']*1e3:.4g} mPa, x_s "
                f"{info['dxs_lsb']*1e6:.4g} um (gap {info['dx_lsb']*1e9:.4g} nm); flow bandwidth {info['f_hi']:.3g} Hz")
    return (f"P_rms {info['P_rms']*1e3:.4g} mW, F_rms {info['F_rms']*1e3:.4g} mN, F_static {info['F_static']*1e3:.3g} mN, "
            f"F_cont {info['F_cont']:.3g} N, -3 dB {info['f_bw']:.4g} Hz, gap/LSB {info['dx_lsb']*1e9:.4g} nm, "
            f"zeta {info['zeta']:.3g}")


def _plot(path, cat, k_mem, drive_v, drive_i, spec):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy import signal
    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    codes = np.arange(0, 40)
    for name, act in cat.items():
        dyn = actuator_dynamics(act, k_mem, drive_v, drive_i, spec.damping_ratio)
        for mode, ls in (("voltage", "-"), ("current", "--")):
            gap = np.clip(spec.gap_open - codes * dyn[mode]["dx_per_lsb"], spec.gap_min, None)
            axs[0].step(codes, gap * 1e6, ls, where="post", label=f"{name} {mode}")
            L, R, Kf, m = act.inductance, act.resistance, act.force_constant, act.moving_mass
            c = 2 * spec.damping_ratio * math.sqrt(k_mem * m)
            if mode == "voltage":
                num, den = [drive_v.voltage_gain * Kf], np.polyadd(np.polymul([L, R], [m, c, k_mem]), [Kf ** 2, 0])
            else:
                Kp, Ki = drive_i.loop_gain(L, R)
                num = np.polymul([drive_i.transconductance * Kf], [Kp, Ki])
                den = np.polyadd(np.polymul([L, R + Kp, Ki], [m, c, k_mem]), [Kf ** 2, 0, 0])
            t = np.linspace(0, 3.0, 3000)
            _, y = signal.step(signal.lti(num, den), T=t)
            axs[1].plot(t, y / (num[-1] / den[-1]), ls, label=f"{name} {mode}")
    axs[0].set_xlabel("DAC code above 0 V")
    axs[0].set_ylabel("static gap (um)")
    axs[0].set_title("gap vs DAC LSB (p = 0)")
    axs[0].legend(fontsize=7)
    axs[1].set_xlabel("t (s)")
    axs[1].set_ylabel("x / x_static")
    axs[1].set_title("open-loop step response")
    axs[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def register_cli(subparsers):
    p = subparsers.add_parser("size-actuator", help="size the valve's voice coil and drive (CasADi NLP)",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("--spec", help="YAML file overriding Spec fields (SI values)")
    p.add_argument("--out", default="results/size-actuator", help="output directory")
    p.set_defaults(func=run)
    return p


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="size-actuator")
    sub = ap.add_subparsers(dest="cmd", required=True)
    register_cli(sub)
    args = ap.parse_args(["size-actuator", *(argv or [])])
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main(__import__("sys").argv[1:]))

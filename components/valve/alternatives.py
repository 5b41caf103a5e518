"""``cosim valve-alternatives``: the actuators a device builder would weigh, on one footing.

For each alternative (issue 15, item 4) the scenario that runs it is resolved (its setup hooks
commission it exactly as a run would), and from the commissioned device:

* resolution at the cell: |G| x (least significant step), G = d x_s / d delta the commissioned
  plant gain (um/V) and the step the smallest change the actuator can make, in command volts:
  the DAC LSB (16 bit over 20 V, components/data/drive_tue_dacs.yaml) for the voice coils, the
  regulator's set-point resolution over its S_p (Pa/V) for the regulator;
* frequency response of x_s per least significant step, 0.1-1000 Hz: the voice coils from the
  linearised two-way valve-chip plant (components.valve.plant_response.linearise, the
  preload included), the regulator from the chip network linearised about its commissioned
  operating point (the Norton-equivalent flows p_r / R_2) times its first-order lag
  1 / (1 + j w tau), the pneumatic valves from time-domain sine runs of the commissioned chip
  and valves (:func:`pneumatic_sine`, 7 frequencies to 300 Hz, below the 1 kHz update's Nyquist: the membrane is quasi-static and its
  swept flow and gap enter the chip as in a run); bandwidth = the lowest frequency where |H|
  falls 3 dB below |H(0.1 Hz)|;
* noise at the cell: the voice coils' only modelled source is the quantisation, LSB/sqrt(12)
  of command (x |G|); the regulators' (and the pneumatic control lines') Ornstein-Uhlenbeck
  pressure noise sigma_n on each side,
  independent: x_s RMS = |G| sqrt(2) sigma_n / S_p (quasi-static: its 16 Hz band is far below
  the chip's RC corners);
* heating: the coil's R i^2 at the commissioned bias (R at 25 C; 0 for a current-driven coil
  with zero bias current); the regulator puts no heat into the chip.

The holdable strain rate is not computed here: it is measured by ``cosim envelope`` on the
same scenarios (constant e held, bisection), see scenarios/results/valve_alternatives.md.
Outputs: ``alternatives.json`` and ``alternatives_frf.png`` in ``--out``.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from cosim.scenario import given_parameters, read_scenario, si_parameters

from .plant_response import sine_exchange

SCENARIOS = {
    "voice coil, voltage drive (hold_and_ramp)": "scenarios/hold_and_ramp.yaml",
    "voice coil, current drive + preload": "scenarios/hold_and_ramp_current_drive.yaml",
    "pressure regulators on the outlets": "scenarios/hold_and_ramp_pressure_regulator.yaml",
    "on-chip pneumatic (Quake) valves": "scenarios/hold_and_ramp_pneumatic.yaml",
}
F_SINE_HZ = (0.1, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0)     # below the regulators' 500 Hz update Nyquist
F_HZ = np.logspace(-1, 3, 81)


def _controller_values(raw: dict) -> tuple[float, float, float]:
    """(bias V, plant gain m/V, first hold level's main flow m^3/s) as commissioned."""
    from components.control.commissioning import operating_flow
    _, ctrl = si_parameters(raw, "controller")
    return ctrl["bias_command"], ctrl["plant_gain"], operating_flow(ctrl)


def _bandwidth(f, mag) -> float:
    below = np.flatnonzero(mag < mag[0] / math.sqrt(2.0))
    return float(f[below[0]]) if len(below) else float("inf")


def _coil(raw: dict) -> dict:
    from components.valve.plant_response import linearise
    bias, G, q = _controller_values(raw)
    from components.device import lumped
    cls, vp = given_parameters(raw, "valve_left")
    _, chip = si_parameters(lumped(raw), "chip")
    valve_params = {k: v for k, v in vp.items() if k not in ("initial_command", "initial_p_gauge")}
    valve = cls("v", **valve_params)
    lsb = valve.drive.lsb
    P = linearise({k: chip[k] for k in ("width", "viscosity", "junction_distance", "tube_length_main",
                                        "tube_length_cell")}, valve_params, q_main=q, bias=bias)
    H = P.frequency_response(F_HZ, per_command=True)[:, 0] * lsb
    i_bias = valve.drive.amplifier(bias) / (valve.R25 if valve.drive.mode == "voltage" else 1.0)
    return dict(step=f"{lsb * 1e3:.4g} mV (DAC LSB)", step_V=lsb, G_um_per_V=1e6 * G,
                um_per_step=abs(1e6 * G * lsb), noise_um=abs(1e6 * G) * lsb / math.sqrt(12.0),
                bias_current_A=i_bias, heating_W=valve.R25 * i_bias ** 2,
                frf_um_per_step=np.abs(H) * 1e6, linearised_static_um_per_V=float(P.static_gain()[0]) * 1e6)


def chip_frf(chip, gap, q_main, R2, f) -> np.ndarray:
    """x_s per Pa of differential reservoir pressure (p_l = +1/2, p_r = -1/2 Pa), the chip's
    continuous form linearised by central differences (it is linear in its flows)."""
    u0 = np.array([q_main, 0.0, gap, gap, 0.0, 0.0])
    du = np.array([0.0, 0.0, 0.0, 0.0, 0.5 / R2, -0.5 / R2])
    s = chip.system(gap, gap)
    x0 = np.zeros_like(chip.x)
    x0[:chip.nc] = np.linalg.solve(s["A"], -s["B"] @ chip.flows_in(u0))
    n = chip.nc
    names = chip.output_names()
    k = names.index("x_stagnation")
    A = np.empty((n, n))
    C = np.empty(n)
    for j in range(n):
        e = np.zeros_like(x0)
        e[j] = 1e-3
        A[:, j] = (chip.derivatives(0, x0 + e, u0)[:n] - chip.derivatives(0, x0 - e, u0)[:n]) / 2e-3
        C[j] = (chip.outputs(0, x0 + e, u0)[k] - chip.outputs(0, x0 - e, u0)[k]) / 2e-3
    B = (chip.derivatives(0, x0, u0 + du)[:n] - chip.derivatives(0, x0, u0 - du)[:n]) / 2.0
    D = (chip.outputs(0, x0, u0 + du)[k] - chip.outputs(0, x0, u0 - du)[k]) / 2.0
    return np.array([C @ np.linalg.solve(2j * np.pi * fk * np.eye(n) - A, B) + D for fk in f])


def _regulator(raw: dict) -> dict:
    bias, G, q = _controller_values(raw)
    cls, rp = given_parameters(raw, "regulator_left")
    reg = cls("r", **rp)
    ccls, cp = given_parameters(raw, "chip")
    chip = ccls("chip", **cp)
    step_V = max(reg.p.resolution, 0.0) / reg.gain
    H_pa = chip_frf(chip, reg.p.restriction_gap, q, reg.R2, F_HZ)
    lag = 1.0 / (1.0 + 2j * np.pi * F_HZ * reg.p.time_constant)
    H = H_pa * lag * reg.p.resolution
    return dict(step=f"{reg.p.resolution:.3g} Pa (set-point resolution)", step_V=step_V, G_um_per_V=1e6 * G,
                um_per_step=abs(1e6 * G * step_V),
                noise_um=abs(1e6 * G) * math.sqrt(2.0) * reg.p.noise_rms / reg.gain,
                bias_current_A=0.0, heating_W=0.0, bias_pressure_Pa=reg.gain * bias,
                frf_um_per_step=np.abs(H) * 1e6, linearised_static_um_per_V=float(abs(H_pa[0])) * reg.gain * 1e6)


def pneumatic_sine(raw: dict, frequency: float, amplitude: float, cycles: int = 3) -> float:
    """|x_s| amplitude (m) for delta = amplitude sin(2 pi f t) on the commissioned pneumatic
    device, time domain: the chip's exact step and the valves' implicit membrane step in a
    Gauss-Seidel exchange (valves first, the chip with their step-mean swept flows and gaps),
    regulators ideal (no quantisation, no noise) but with their lag; the last two cycles are
    fitted with offset + trend + sin + cos (least squares)."""
    bias, G, q = _controller_values(raw)
    ccls, cp = given_parameters(raw, "chip")
    chip = ccls("chip", **cp)
    valves = []
    for n in ("valve_left", "valve_right"):
        cls, vp = given_parameters(raw, n)
        valves.append(cls(n, **{**vp, "ideal_dac": True}))
    g = [v.get_output("gap") for v in valves]
    chip.set_inputs(dict(q_main=q, q_cell=0.0, gap_left=g[0], gap_right=g[1]))
    chip.do_step(0.0, 100.0)
    return sine_exchange(chip, valves, q, 0.0, bias, frequency, amplitude,
                         1.0 / (200.0 * frequency), cycles)[0]


def _pneumatic(raw: dict) -> dict:
    bias, G, q = _controller_values(raw)
    cls, vp = given_parameters(raw, "valve_left")
    v = cls("v", **vp)
    S = v.supply.gain                                   # Pa per command volt
    step_V = v.p.resolution / S
    amp = 20 * step_V
    H = np.array([pneumatic_sine(raw, f, amp) / amp for f in F_SINE_HZ]) * step_V
    return dict(step=f"{v.p.resolution:.3g} Pa (control set-point resolution)", step_V=step_V,
                G_um_per_V=1e6 * G, um_per_step=abs(1e6 * G * step_V),
                noise_um=abs(1e6 * G) * math.sqrt(2.0) * v.p.noise_rms / S, bias_current_A=0.0, heating_W=0.0,
                bias_control_pressure_Pa=S * bias, membrane_compliance_m3_per_Pa=v.area * v.c_w,
                f_Hz=list(F_SINE_HZ), frf_um_per_step=H * 1e6, linearised_static_um_per_V=float(H[0] / step_V) * 1e6)


def study(out_dir: str | Path) -> dict:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = {}
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for name, path in SCENARIOS.items():
        _, raw = read_scenario(path)
        kind = raw["components"].get("valve_left", {}).get("type", "")
        r = (_regulator(raw) if "regulator_left" in raw["components"] else
             _pneumatic(raw) if kind.endswith(":PneumaticValve") else _coil(raw))
        f = np.asarray(r.pop("f_Hz", F_HZ))
        r["bandwidth_Hz"] = _bandwidth(f, r["frf_um_per_step"])
        r["f_Hz"] = [float(v) for v in f]
        ax.loglog(f, r["frf_um_per_step"], "o-" if len(f) < len(F_HZ) else "-", label=name)
        r["frf_um_per_step"] = [float(v) for v in r["frf_um_per_step"]]
        rows[name] = {"scenario": path, **r}
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("|x_s| per least significant step (um)")
    ax.set_title("stagnation point per least significant actuator step (two-way plant, 0.5 uL/min)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "alternatives_frf.png", dpi=90)
    plt.close(fig)
    (out / "alternatives.json").write_text(json.dumps({"f_Hz": list(map(float, F_HZ)), "rows": rows}, indent=1))
    return rows


def register_cli(subparsers):
    p = subparsers.add_parser("valve-alternatives", help="resolution, bandwidth, noise, heating of the valve alternatives")
    p.add_argument("--out", default="results/valve-alternatives", help="output directory (PNG + JSON)")

    def run(args):
        rows = study(args.out)
        for name, r in rows.items():
            print(f"{name:44s} G {r['G_um_per_V']:9.4g} um/V  {r['um_per_step']:.3g} um/step ({r['step']})  "
                  f"bandwidth {r['bandwidth_Hz']:.3g} Hz  noise {r['noise_um']:.3g} um RMS  heating {r['heating_W']:.3g} W")
        print(f"wrote {args.out}/alternatives.json, alternatives_frf.png")
        return 0
    p.set_defaults(func=run)

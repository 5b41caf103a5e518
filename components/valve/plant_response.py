"""The linearised valve-chip plant and its frequency response (one-way and two-way).

What the controller drives is the chip network with its two membrane valves.  About a steady
operating point (pump flows held, both valves at a bias command) the continuous forms of
``components.fluidics.chip:ChipNetwork`` and ``components.valve.valves:MembraneValve`` are
linearised by central finite differences and stacked into one state space

    dX/dt = A X + B u,   y = C X + D u,   X = [chip pressures, (i, x, v[, q_PI]) per valve]

with u = the differential command delta (command_left = bias + delta/2, command_right =
bias - delta/2, as the controller applies it) and y = [x_stagnation, p_chamber_left,
gap_left - gap_right].  Two couplings:

* ``two_way=True``: the valves' swept flows q_displaced = A_p dx/dt enter the chip and the
  chamber pressures load the tips (the physics; valves.py, chip.py);
* ``two_way=False``: the gaps set the resistances, the tips feel the pressure, but no swept
  flow enters the network (the model before the two-way interface).

H(j w) = C (j w I - A)^-1 B + D is evaluated directly (no time stepping).  In current drive
(``drive_mode: current``) the same response per ampere of current reference is H / G_i (the
amplifier's transconductance); ``per`` reports which.  The Jacobian is built once per call
from the components' own ``derivatives``/``outputs``, so the plant follows any change of
the models; ``operating_point`` settles the static coupling by a fixed point on the gaps.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from components.fluidics.chip import ChipNetwork
from components.valve.valves import MembraneValve

OUTPUTS = ("x_stagnation", "p_chamber_left", "gap_difference")
_VOLTAGE_STATES = (0, 1, 2)           # current, position, velocity
_CURRENT_STATES = (0, 1, 2, 8)        # ... and the current loop's PI integral


@dataclass
class LinearPlant:
    """dX/dt = A X + B delta, y = C X + D delta (outputs ``OUTPUTS``), about ``operating``."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    operating: dict
    per: str                                  # "V" (command) or "A" (current reference)
    input_gain: float                         # amplifier gain (V/V or A/V)

    def frequency_response(self, f, per_command: bool = False) -> np.ndarray:
        """H(j 2 pi f) (rows: frequencies, columns: OUTPUTS) per amp of current reference in
        current drive, per command volt otherwise; ``per_command``: per command volt in either
        drive (the controller's G, a DAC step's effect)."""
        f = np.atleast_1d(np.asarray(f, float))
        n = self.A.shape[0]
        H = np.empty((len(f), self.C.shape[0]), complex)
        for k, fk in enumerate(f):
            H[k] = (self.C @ np.linalg.solve(2j * np.pi * fk * np.eye(n) - self.A, self.B)).ravel() + self.D.ravel()
        return H if per_command or self.per != "A" else H / self.input_gain

    def static_gain(self) -> np.ndarray:
        return (self.D - self.C @ np.linalg.solve(self.A, self.B)).ravel()

    def slowest_time_constant(self) -> float:
        """-1 / max Re(eig A) [s]: the membrane's slow mode on the two-way valves."""
        return float(-1.0 / np.linalg.eigvals(self.A).real.max())

    def gap_after(self, gap_start: float, t: float) -> float:
        """The gap ``t`` after leaving ``gap_start`` at this flow: relaxed along the slowest
        mode towards this operating point's balance, g = g_bal + (g_0 - g_bal) exp(-t / tau)."""
        g_bal = self.operating["gap_left"]
        return float(g_bal + (gap_start - g_bal) * np.exp(-t / self.slowest_time_constant()))


class Assembly:
    """Chip + two valves wired as in hold_and_ramp, evaluated through their continuous forms."""

    def __init__(self, chip_parameters, valve_parameters, q_main, q_cell, bias, two_way):
        self.chip = ChipNetwork("chip", **(chip_parameters or {}))
        vp = dict(valve_parameters or {})
        vp.setdefault("ideal_dac", True)
        self.valves = [MembraneValve("valve_left", **vp), MembraneValve("valve_right", **vp)]
        self.q = (q_main, q_cell)
        self.bias = bias
        self.two_way = two_way
        self.nc = self.chip.nc
        self.vs = list(_CURRENT_STATES if self.valves[0].drive.mode == "current" else _VOLTAGE_STATES)
        self.nv = len(self.vs)

    def unpack(self, X):
        xc = np.concatenate([X[:self.nc], self.chip.x[self.nc:]])
        xv = []
        for k, v in enumerate(self.valves):
            x = v.x.copy()
            x[self.vs] = X[self.nc + k * self.nv:self.nc + (k + 1) * self.nv]
            xv.append(x)
        return xc, xv

    def chip_inputs(self, xv):
        gaps = [v.outputs(0.0, x, v.u)[0] for v, x in zip(self.valves, xv)]
        qd = [v.area * x[2] if self.two_way else 0.0 for v, x in zip(self.valves, xv)]
        return np.array([self.q[0], self.q[1], gaps[0], gaps[1], qd[0], qd[1]])

    def evaluate(self, X, delta):
        """(dX/dt, y) of the coupled continuous forms."""
        xc, xv = self.unpack(X)
        uc = self.chip_inputs(xv)
        yc = dict(zip(ChipNetwork.output_names(), self.chip.outputs(0.0, xc, uc)))
        dxc = self.chip.derivatives(0.0, xc, uc)[:self.nc]
        dxv = []
        for k, (v, x) in enumerate(zip(self.valves, xv)):
            side = ("left", "right")[k]
            u = np.array([self.bias + (0.5 if k == 0 else -0.5) * delta, yc[f"p_chamber_{side}"], 0.0])
            dxv.append(v.derivatives(0.0, x, u)[self.vs])
        y = np.array([yc["x_stagnation"], yc["p_chamber_left"], uc[2] - uc[3]])
        return np.concatenate([dxc] + dxv), y


def operating_point(asm: Assembly) -> np.ndarray:
    """Steady state at delta = 0: chip settled for the gaps, valves in static equilibrium.

    Both valves are alike, so one gap g solves  K_f i + F_0 = k (h0 - g) + A_p p_chamber(g)  (with
    the chip at its steady state for gaps g, g); Brent's method on the open-most bracket (a
    fixed point on the gaps diverges for the high-gain bench coil, whose pressure feedback
    A_p dp/dx exceeds k).
    """
    from scipy.optimize import brentq

    chip, valves = asm.chip, asm.valves
    v = valves[0]

    def settle(g):                       # the chip's steady state for held gaps: A p + B q = 0
        u = np.array([asm.q[0], asm.q[1], g, g, 0.0, 0.0])
        sysd = chip.system(g, g)
        chip.x[:] = 0.0
        chip.x[:asm.nc] = np.linalg.solve(sysd["A"], -sysd["B"] @ chip.flows_in(u))
        chip.set_input_vector(u)
        return dict(zip(ChipNetwork.output_names(), chip.outputs(0.0, chip.x, chip.u)))

    d = v.drive.amplifier(asm.bias)

    def residual(g):
        z = v.core.equilibrium(d, settle(g)["p_chamber_left"] - v.preload_pressure)
        return (v.p.gap_open - z[1]) - g
    # the open-most balance: scan down from the open gap for the first sign change (a
    # high-gain coil also balances near the leak gap against kPa of chamber pressure)
    grid = np.geomspace(v.p.gap_open, v.p.gap_min * 1.0001, 60)
    r = [residual(grid[0])]
    for j in range(1, len(grid)):                    # stop at the first sign change
        r.append(residual(grid[j]))
        if r[j - 1] * r[j] <= 0:
            g = brentq(residual, grid[j], grid[j - 1], xtol=1e-15, rtol=1e-13)
            break
    else:
        g = grid[int(np.argmin(np.abs(r)))]
    y = settle(g)
    for k, valve in enumerate(valves):
        z = valve.core.equilibrium(d, y[("p_chamber_left", "p_chamber_right")[k]] - valve.preload_pressure)
        valve.x[0], valve.x[1], valve.x[2], valve.x[8] = z[0], z[1], 0.0, z[7]
    return np.concatenate([chip.x[:asm.nc]] + [valve.x[asm.vs] for valve in valves])


def held_gap_point(asm: Assembly, gap: float) -> np.ndarray:
    """The state a hold runs at: both gaps frozen at ``gap``, every faster mode relaxed.

    The two-way membrane's slow mode (tip motion against the swept flow through the chamber,
    tau ~ A_p^2 R_chamber / k: 24 s on hold_and_ramp's sized coil, from the eigenvalues of
    this plant) keeps the gaps where the last balance left them for the seconds of a hold,
    while the chip's RC modes (0.16, 0.8 s) and the coil and mechanics (< 1 ms) settle.  So
    at a new flow the state is: positions x = gap_open - gap, and the rest (chip pressures,
    coil currents at the bias, tip velocities: the slow drift v, its swept flow A_p v in the
    chip) solving dX_fast/dt = 0 (chord iteration on the finite-difference Jacobian at the
    start: at held gaps the fast subsystem is nearly linear).
    """
    X = operating_point(asm)                          # the coil currents at the bias
    pos = [asm.nc + k * asm.nv + 1 for k in range(2)]
    X[pos] = asm.valves[0].p.gap_open - gap
    fast = [j for j in range(len(X)) if j not in pos]
    A = jacobians(asm, X)[0][np.ix_(fast, fast)]
    for _ in range(20):
        dX = np.linalg.solve(A, -asm.evaluate(X, 0.0)[0][fast])
        X[fast] += dX
        if np.all(np.abs(dX) <= 1e-10 * np.maximum(np.abs(X[fast]), state_scale(asm)[fast])):
            break
    return X


def state_scale(asm: Assembly) -> np.ndarray:
    """The states' scales (finite-difference steps, convergence): 1 mPa, 1 uA, 0.1 nm, 1 nm/s, 1 nA s."""
    return np.concatenate([np.full(asm.nc, 1e-3)] + [np.array([1e-6, 1e-10, 1e-9, 1e-9])[:asm.nv]] * 2)


def central_difference(fun, X0: np.ndarray, h: np.ndarray) -> np.ndarray:
    """d fun / dX at X0 by central differences with the steps h (fun returns one flat array)."""
    cols = []
    for j in range(len(X0)):
        e = np.zeros(len(X0))
        e[j] = h[j]
        cols.append((fun(X0 + e) - fun(X0 - e)) / (2 * h[j]))
    return np.ascontiguousarray(np.array(cols).T)   # row-major as a filled matrix: the same BLAS paths downstream


def jacobians(asm: Assembly, X0: np.ndarray):
    """(A, B, C, D) of the coupled continuous forms at X0, by central differences."""
    n = len(X0)
    AC = central_difference(lambda X: np.concatenate(asm.evaluate(X, 0.0)), X0,
                            1e-4 * np.maximum(np.abs(X0), state_scale(asm)))
    dd = 1e-6
    fp, yp = asm.evaluate(X0, dd)
    fm, ym = asm.evaluate(X0, -dd)
    return AC[:n], ((fp - fm) / (2 * dd))[:, None], AC[n:], ((yp - ym) / (2 * dd))[:, None]


def linearise(chip_parameters: dict | None = None, valve_parameters: dict | None = None,
              q_main: float = 0.5e-9 / 60, q_cell: float = 0.0, bias: float = 0.787,
              two_way: bool = True, held_gap: float | None = None) -> LinearPlant:
    """The linear plant about the steady state at ``bias`` (see the module docstring), or with
    ``held_gap``: about the hold's state with both gaps frozen there (:func:`held_gap_point`)."""
    asm = Assembly(chip_parameters, valve_parameters, q_main, q_cell, bias, two_way)
    X0 = operating_point(asm) if held_gap is None else held_gap_point(asm, held_gap)
    f0 = asm.evaluate(X0, 0.0)[0]
    A, B, C, D = jacobians(asm, X0)
    v = asm.valves[0]
    per = "A" if v.drive.mode == "current" else "V"
    gaps = asm.chip_inputs(asm.unpack(X0)[1])[2:4]
    yc = dict(zip(ChipNetwork.output_names(), asm.chip.outputs(0.0, *_chip_state(asm, X0))))
    balanced = [j for j in range(len(X0)) if held_gap is None or j not in (asm.nc + 1, asm.nc + asm.nv + 1)]
    operating = dict(gap_left=float(gaps[0]), gap_right=float(gaps[1]), p_chamber=float(yc["p_chamber_left"]),
                     R_chamber=float(yc["R_chamber_left"]), strain_rate=float(yc["strain_rate"]),
                     fluid_damping=float(v.area ** 2 * yc["R_chamber_left"]), residual=float(np.abs(f0[balanced]).max()))
    return LinearPlant(A, B, C, D, operating, per, v.drive.gain())


def _chip_state(asm: Assembly, X) -> tuple:
    xc, xv = asm.unpack(X)
    return xc, asm.chip_inputs(xv)


def simulate_sine(chip_parameters: dict | None, valve_parameters: dict | None, frequency: float,
                  amplitude: float, q_main: float = 0.5e-9 / 60, q_cell: float = 0.0, bias: float = 0.787,
                  cycles: int = 3, step: float = 1e-4) -> tuple[float, float]:
    """Amplitude and phase of x_stagnation for delta = amplitude sin(2 pi f t), time domain.

    The nonlinear components step (``do_step``) from the operating point, valves first, then
    the chip with the valves' step-mean swept flows and gaps (a Gauss-Seidel exchange at
    ``step``); the DAC is continuous and ideal, the command taken at each step's midpoint.
    The last two cycles are fitted with offset + trend + sin + cos (least squares).
    """
    vp = dict(valve_parameters or {}, dac_update_rate=0.0)
    asm = Assembly(chip_parameters, vp, q_main, q_cell, bias, two_way=True)
    operating_point(asm)
    for v in asm.valves:
        v.x[4:8] = 0.0
    return sine_exchange(asm.chip, asm.valves, q_main, q_cell, bias, frequency, amplitude, step, cycles)


def sine_exchange(chip, valves, q_main: float, q_cell: float, bias: float, frequency: float,
                  amplitude: float, step: float, cycles: int) -> tuple[float, float]:
    """Amplitude (m) and phase of x_stagnation for the differential command
    delta = amplitude sin(2 pi f t) about ``bias``, from the components' current state: the valves
    step first, then the chip with their step-mean swept flows and gaps (a Gauss-Seidel exchange
    at ``step``), the command taken at each step's midpoint; the last two cycles are fitted with
    offset + trend + sin + cos (least squares)."""
    n = int(round(cycles / frequency / step))
    t_out, xs = np.empty(n), np.empty(n)
    y = dict(zip(chip.output_names(), chip.outputs(0.0, chip.x, chip.u)))
    for k in range(n):
        t = k * step
        delta = amplitude * np.sin(2 * np.pi * frequency * (t + 0.5 * step))
        g0 = [v.get_output("gap") for v in valves]
        for j, (v, side) in enumerate(zip(valves, ("left", "right"))):
            v.set_inputs({"command": bias + (0.5 if j == 0 else -0.5) * delta,
                          "p_gauge": y[f"p_chamber_{side}"], "R_chamber": y[f"R_chamber_{side}"]})
            v.do_step(t, step)
        g1 = [v.get_output("gap") for v in valves]
        chip.set_inputs(dict(q_main=q_main, q_cell=q_cell, gap_left=g0[0], gap_right=g0[1],
                             q_displaced_left=valves[0].get_output("q_displaced"),
                             q_displaced_right=valves[1].get_output("q_displaced")),
                        dict(gap_left=(g1[0] - g0[0]) / step, gap_right=(g1[1] - g0[1]) / step))
        chip.do_step(t, step)
        y = chip.get_outputs()
        t_out[k], xs[k] = t + step, y["x_stagnation"]
    sel = t_out >= t_out[-1] - 2.0 / frequency
    w = 2 * np.pi * frequency
    ts = t_out[sel]
    M = np.column_stack([np.ones_like(ts), ts, np.sin(w * ts), np.cos(w * ts)])
    c = np.linalg.lstsq(M, xs[sel], rcond=None)[0]
    return float(np.hypot(c[2], c[3])), float(np.arctan2(c[3], c[2]))


# ---------------------------------------------------------------------------------------
# the study: one-way against two-way, for the actuators of the project
# ---------------------------------------------------------------------------------------
# the one-way sizing (before issue 15) and the two-way sizing of cosim size-actuator
SIZED_VALVE = dict(actuator="A12-17-000A", force_constant=2.912, resistance=4.0, inductance=0.4e-3,
                   moving_mass=13.01e-3, amplifier_gain=0.6322, guide_spring=2118.0)
TWO_WAY_SIZED_VALVE = dict(actuator="A12-17-000A", force_constant=0.2946, resistance=4.0, inductance=0.4e-3,
                           moving_mass=3.5e-3, amplifier_gain=0.0341)
CASES = {   # name: (valve parameters, bias command V): the valves of the scenarios, before/after issue 15
    "two-way sizing (hold_and_ramp)": (TWO_WAY_SIZED_VALVE, 0.661),
    "sized coil, voltage drive": (SIZED_VALVE, 0.787),
    # amplifier_gain 0.6322 A/V in current mode: the same 0.124 A bias current as in voltage drive
    "sized coil, current drive": (dict(SIZED_VALVE, drive_mode="current"), 0.787 / 4.0),
    "bench A12-17-000A": ({"actuator": "A12-17-000A"}, 0.615e-3),
}


def study(out_dir, width: float = 100e-6, q_main: float = 0.5e-9 / 60, f=None) -> dict:
    """FRF plots (PNG) and a JSON of |x_s|, |p_chamber| per V (or A) for CASES, both couplings."""
    import json
    from pathlib import Path

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    f = np.logspace(-1, 3, 121) if f is None else np.asarray(f, float)
    table = {}
    fig, ax = plt.subplots(3, len(CASES), figsize=(4.5 * len(CASES), 10), sharex=True, squeeze=False)
    for col, (name, (vp, bias)) in enumerate(CASES.items()):
        table[name] = {}
        for two_way, style in ((True, "-"), (False, "--")):
            P = linearise({"width": width}, vp, q_main=q_main, bias=bias, two_way=two_way)
            H = P.frequency_response(f)
            label = "two-way" if two_way else "one-way"
            unit = P.per
            ax[0, col].loglog(f, np.abs(H[:, 0]) * 1e6, style, label=label)
            ax[1, col].loglog(f, np.abs(H[:, 1]), style, label=label)
            ax[2, col].semilogx(f, np.degrees(np.unwrap(np.angle(H[:, 0]))), style, label=label)
            pick = [0.1, 1.0, 10.0, 100.0, 1000.0]
            Hp = P.frequency_response(pick)
            table[name][label] = dict(per=unit, operating=P.operating,
                                      f_Hz=pick, xs_um=[float(v) for v in np.abs(Hp[:, 0]) * 1e6],
                                      p_chamber_Pa=[float(v) for v in np.abs(Hp[:, 1])])
        ax[0, col].set_title(f"{name} ({table[name]['two-way']['operating']['gap_left'] * 1e6:.0f} um gaps)")
        ax[0, col].set_ylabel(f"|x_s| per {unit} differential (um/{unit})")
        ax[1, col].set_ylabel(f"|p_chamber| per {unit} (Pa/{unit})")
        ax[2, col].set_ylabel("phase of x_s (deg)")
        ax[2, col].set_xlabel("frequency (Hz)")
        for a in ax[:, col]:
            a.grid(True, which="both", alpha=0.3)
            a.legend()
    fig.suptitle(f"valve-chip plant, W = {width * 1e6:.0f} um, {q_main * 6e10:.2g} uL/min: "
                 "stagnation point and chamber pressure per differential command")
    fig.tight_layout()
    fig.savefig(out / "plant_response.png", dpi=90)
    plt.close(fig)
    (out / "plant_response.json").write_text(json.dumps(table, indent=1))
    return table


def register_cli(subparsers):
    p = subparsers.add_parser("plant-response", help="FRF of the linearised valve-chip plant, one-way vs two-way")
    p.add_argument("--out", default="results/plant-response", help="output directory (PNG + JSON)")
    p.add_argument("--q-main", default="0.5 uL/min", help="main pump flow of the operating point")

    def run(args):
        from cosim.units import UnitError, parse_quantity
        try:
            q = parse_quantity(args.q_main, "m^3/s")
        except UnitError as exc:
            print(f"--q-main = {str(args.q_main)[:40]}: {exc}")
            return 2
        table = study(args.out, q_main=q)
        for name, rows in table.items():
            for label, r in rows.items():
                print(f"{name:28s} {label:8s} |x_s| um/{r['per']} at {r['f_Hz']} Hz: "
                      + ", ".join(f"{v:.3g}" for v in r["xs_um"]))
        print(f"wrote {args.out}/plant_response.png, plant_response.json")
        return 0
    p.set_defaults(func=run)

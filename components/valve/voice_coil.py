"""Voice-coil electromechanics and its drive (DAC + amplifier) for the micro valves.

Equations (thesis section 4.3.4, appendix H; DESIGN.md section 4)
------------------------------------------------------------------
Coil and moving mass (x = tip displacement towards the land, i.e. closing)::

    L di/dt = V - R(T) i - K_b dx/dt                                    (electrical)
    m d2x/dt2 = K_f i - k x - (c + c_fluid) dx/dt - A_p p_eff + F_contact   (mechanical)
    F_contact = -k_c g - c_c dx/dt  when the gap closes (g > 0), else 0

with K_b = K_f (SI; an ideal voice coil conserves energy, the catalogue's 7.35 V s/m vs
7.34 N/A is rounding).  k is the membrane stiffness (components.valve.membrane; two membranes
for the dual valve), c a small structural damping (PDMS loss, damping ratio zeta = 0.05
assumed), A_p p_eff the gauge-pressure force; c_fluid = A_p^2 R_chamber is the fluid's part
of that force taken into the exact step (the two-way interface of valves.py; 0 in the
continuous form, where the chip supplies the whole chamber pressure).  The leak-gap contact is a stiff, critically
damped penalty (k_c = 1e7 N/m by default: a thin confined PDMS layer pressed between the
tip and the PMMA land; between E A/t = 113 N/m unconfined and K A/t ~ 6e7 N/m bulk).

Resistance: R(T) = R25 (1 + tol) (1 + alpha (T - 298.15 K)), alpha = 0.00393 1/K
(copper); ``tol`` covers the +/-12.5 % catalogue tolerance (the thesis's "hot" factor
1.125).  Optional heating: C_th dT/dt = R i^2 - (T - T_amb)/R_th with the catalogue's
(assumed) thermal resistance and C_th = coil mass * 385 J/(kg K).

Drive: a DAC (bits, range, update rate; zero-order hold, quantised to its LSB) feeds an
amplifier in voltage mode, V = sat(G_v u, +/-V_lim), or in current (transconductance)
mode, i_ref = sat(G_i u, +/-I_lim) followed by a PI current loop
V = K_p (i_ref - i) + K_i q, dq/dt = i_ref - i, K_p = 2 pi f_bw L, K_i = K_p R / L (the
zero cancels the coil's electrical pole: i/i_ref = 1/(1 + s/(2 pi f_bw)) without
back-EMF; the integral rejects the back-EMF at low frequency, so the current is exact in
steady state).  The loop's voltage compliance is not enforced but reported.  In voltage mode the amplifier's current limit is not enforced either.

Integration (``CoilCore``)
--------------------------
Between mode switches the system is linear.  With the drive d (V or i_ref) held and the
pressure extrapolated linearly, the augmented state z = [i, x, v, d, p, dp/dt, 1] obeys
dz/dt = A_mode z, and is advanced exactly by z(t+h) = expm(A_mode h) z(t): stable at any h.
Modes are the contact sets (free, right closed, left closed).  A substep is at most 1/16
of the fastest mechanical oscillation period (so a contact is not jumped over); a sign
change of the gap guard is located by Brent's method on the exact flow and the mode
switched there (event location), so the state never leaves the physical region by more
than the penalty.  Energy integrals (electrical input, resistive loss, damping loss, work
against pressure) are exact quadratic-form integrals over the same flow (Van Loan 1978:
expm([[-A^T, Q], [0, A]] h)).  Balance: E_in = E_R + E_damp + W_p + Delta(1/2 L i^2 +
1/2 m v^2 + 1/2 k x^2 + 1/2 k_c g^2).

Sources: thesis appendix H (catalogue, eq. H.1-H.22), section 4.3.6 (TU/e DACS),
section 5.4.2 (moving mass 0.01 kg).  Data: components/data/actuators.yaml,
components/data/drive_tue_dacs.yaml.  SI units throughout.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import yaml

from cosim.units import parse_unit

DATA = Path(__file__).resolve().parents[1] / "data"
ALPHA_CU = 0.00393       # 1/K, copper temperature coefficient at 20-25 C
T_REF = 298.15           # K, 25 C: catalogue resistance temperature


def _si(entry):
    if isinstance(entry, dict) and "value" in entry:
        v = entry["value"]
        if isinstance(v, str):
            return v
        return float(v) * parse_unit(str(entry.get("unit", ""))).factor
    return entry


_PADE13 = (64764752532480000., 32382376266240000., 7771770303897600., 1187353796428800.,
           129060195264000., 10559470521600., 670442572800., 33522128640., 1323241920.,
           40840800., 960960., 16380., 182., 1.)


def expm(A: np.ndarray) -> np.ndarray:
    """Matrix exponential, Pade(13) scaling and squaring (Higham 2005), numpy only.

    Written here because scipy.linalg.expm's LAPACK path is ~300x slower for these 8x8 /
    16x16 matrices on a loaded multi-core box (BLAS thread contention); numpy's small
    solve and matmul are not.  Checked against scipy in the tests.
    """
    A = np.asarray(A, dtype=float)
    n1 = float(np.abs(A).sum(axis=0).max()) if A.size else 0.0
    s = max(0, math.ceil(math.log2(n1 / 5.371920351148152))) if n1 > 5.371920351148152 else 0
    A = A / 2.0 ** s
    b = _PADE13
    ident = np.eye(A.shape[0])
    A2 = A @ A
    A4 = A2 @ A2
    A6 = A4 @ A2
    U = A @ (A6 @ (b[13] * A6 + b[11] * A4 + b[9] * A2) + b[7] * A6 + b[5] * A4 + b[3] * A2 + b[1] * ident)
    V = A6 @ (b[12] * A6 + b[10] * A4 + b[8] * A2) + b[6] * A6 + b[4] * A4 + b[2] * A2 + b[0] * ident
    X = np.linalg.solve(V - U, V + U)
    for _ in range(s):
        X = X @ X
    return X


# ---------------------------------------------------------------------------------------
# catalogue
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Actuator:
    """A voice-coil actuator (SI).  ``stroke`` is the half stroke (+/-)."""

    name: str
    force_constant: float
    resistance: float
    inductance: float
    max_voltage: float
    stroke: float
    moving_mass: float
    coil_mass: float
    back_emf_constant: float | None = None
    resistance_tolerance: float = 0.125
    thermal_resistance: float = 10.0
    max_coil_temperature: float = 428.15
    specific_heat_coil: float = 385.0
    moving_mass_thesis: float | None = None
    sources: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def electrical_time_constant(self) -> float:
        return self.inductance / self.resistance

    @property
    def motor_constant(self) -> float:
        """K_m = K_f / sqrt(R)  (N / sqrt(W))."""
        return self.force_constant / math.sqrt(self.resistance)

    @property
    def thermal_capacitance(self) -> float:
        return self.coil_mass * self.specific_heat_coil

    def resistance_at(self, T: float, tolerance_factor: float = 0.0) -> float:
        return self.resistance * (1.0 + tolerance_factor) * (1.0 + ALPHA_CU * (T - T_REF))

    def continuous_current(self, T_amb: float = T_REF, tolerance_factor: float = 0.125) -> float:
        """Current that heats the coil to its rating in steady state (R at rated temperature)."""
        R = self.resistance_at(self.max_coil_temperature, tolerance_factor)
        return math.sqrt(max(self.max_coil_temperature - T_amb, 0.0) / (self.thermal_resistance * R))


@functools.lru_cache(maxsize=16)
def _parsed_yaml(path: str, mtime_ns: int) -> dict:
    """A data file's parsed YAML, read once per content version (every valve's set-up reads
    the catalogue and the drive file; the commissioning builds ~50 valves). Read-only."""
    return yaml.safe_load(Path(path).read_text())


def _read_yaml(path: Path) -> dict:
    return _parsed_yaml(str(path.resolve()), path.stat().st_mtime_ns)


def load_catalogue(path: str | Path | None = None) -> dict[str, Actuator]:
    path = Path(path) if path else DATA / "actuators.yaml"
    raw = _read_yaml(path)["actuators"]
    out = {}
    for name, d in raw.items():
        vals = {k: _si(v) for k, v in d.items() if k != "description"}
        tau = vals.pop("electrical_time_constant", None)
        if "inductance" not in vals:
            vals["inductance"] = tau * vals["resistance"]
        sources = {k: v.get("source", "") for k, v in d.items() if isinstance(v, dict)}
        out[name] = Actuator(name=name, sources=sources, **vals)
    return out


def get_actuator(name: str, path=None) -> Actuator:
    cat = load_catalogue(path)
    if name not in cat:
        raise KeyError(f"unknown actuator '{name}'; catalogue has {sorted(cat)}")
    return cat[name]


@dataclass(frozen=True)
class Drive:
    """DAC (zero-order hold, quantised) + amplifier (voltage or current mode)."""

    bits: int = 16
    v_min: float = -10.0
    v_max: float = 10.0
    update_rate: float = 1000.0        # Hz; 0 = continuous (no hold)
    mode: str = "voltage"
    voltage_gain: float = 1.7
    voltage_limit: float = 17.0
    current_limit: float = 5.33
    transconductance: float = 0.5
    current_loop_bandwidth: float = 5000.0
    ideal_dac: bool = False

    def __post_init__(self):
        if self.mode not in ("voltage", "current"):
            raise ValueError("drive mode must be 'voltage' or 'current'")
        if self.v_max <= self.v_min:
            raise ValueError("DAC range must have v_max > v_min")

    @property
    def lsb(self) -> float:
        return (self.v_max - self.v_min) / 2.0 ** self.bits

    def quantise(self, u: float) -> float:
        """DAC output for the command u: clipped to the range and rounded to an LSB code."""
        u = float(np.clip(u, self.v_min, self.v_max)) if math.isfinite(u) else 0.0
        if self.ideal_dac or self.bits <= 0:
            return u
        code = min(max(round((u - self.v_min) / self.lsb), 0), 2 ** self.bits - 1)
        return self.v_min + code * self.lsb

    def amplifier(self, u_dac: float) -> float:
        """Drive quantity d: coil voltage (voltage mode) or current reference (current mode)."""
        if self.mode == "voltage":
            return float(np.clip(self.voltage_gain * u_dac, -self.voltage_limit, self.voltage_limit))
        return float(np.clip(self.transconductance * u_dac, -self.current_limit, self.current_limit))

    def gain(self) -> float:
        """Small-signal gain (V/V or A/V) of the amplifier."""
        return self.voltage_gain if self.mode == "voltage" else self.transconductance

    def loop_gain(self, L: float, R: float) -> float:
        """PI current loop (K_p V/A, K_i V/(A s)): bandwidth f_bw, zero at the pole R/L."""
        Kp = 2.0 * math.pi * self.current_loop_bandwidth * L
        return Kp, Kp * R / L


def load_drive(path: str | Path | None = None, **overrides) -> Drive:
    path = Path(path) if path else DATA / "drive_tue_dacs.yaml"
    raw = _read_yaml(path)
    dac, amp = raw["dac"], raw["amplifier"]
    kw = dict(bits=int(_si(dac["bits"])), v_min=_si(dac["v_min"]), v_max=_si(dac["v_max"]),
              update_rate=_si(dac["update_rate"]), mode=str(_si(amp["mode"])),
              voltage_gain=_si(amp["voltage_gain"]), voltage_limit=_si(amp["voltage_limit"]),
              current_limit=_si(amp["current_limit"]), transconductance=_si(amp["transconductance"]),
              current_loop_bandwidth=_si(amp["current_loop_bandwidth"]))
    kw.update({k: v for k, v in overrides.items() if v is not None})
    return Drive(**kw)


# ---------------------------------------------------------------------------------------
# the exact piecewise-linear core
# ---------------------------------------------------------------------------------------
I_, X_, V_, D_, P_, PD_, ONE_, Q_ = range(8)
NZ = 8


@dataclass
class CoilParams:
    L: float
    R: float
    Kf: float
    m: float
    k: float
    c: float
    area: float
    k_c: float
    c_c: float
    x_contact: tuple          # ((sign, x_c), ...): contact j active when sign*x > x_c
    mode: str = "voltage"
    K_p: float = 0.0
    K_i: float = 0.0
    c_fluid: float = 0.0      # fluid damping A_p^2 R_chamber (co-simulation interface, see valves.py)


class CoilCore:
    """Exact (matrix-exponential) integrator of the coil + mass + membrane + contacts."""

    MAX_EVENTS = 2000

    def __init__(self, prm: CoilParams):
        self.prm = prm
        self._cache: dict = {}
        self.z = np.zeros(NZ)
        self.z[ONE_] = 1.0
        self.energy = np.zeros(4)   # E_in, E_R, E_damp, W_p
        self.n_events = 0

    # -- matrices -----------------------------------------------------------------------
    def set_resistance(self, R: float):
        if R != self.prm.R:
            self.prm = replace(self.prm, R=R)
            self._cache.clear()

    def set_fluid_damping(self, c_fluid: float):
        if c_fluid != self.prm.c_fluid:
            self.prm = replace(self.prm, c_fluid=c_fluid)
            self._cache.clear()

    def A(self, modeset: tuple) -> np.ndarray:
        p = self.prm
        A = np.zeros((NZ, NZ))
        if p.mode == "voltage":
            A[I_, D_] = 1.0 / p.L
            A[I_, I_] = -p.R / p.L
        else:
            A[I_, D_] = p.K_p / p.L
            A[I_, I_] = -(p.K_p + p.R) / p.L
            A[I_, Q_] = p.K_i / p.L
            A[Q_, D_] = 1.0
            A[Q_, I_] = -1.0
        A[I_, V_] = -p.Kf / p.L
        A[X_, V_] = 1.0
        A[V_, I_] = p.Kf / p.m
        A[V_, X_] = -p.k / p.m
        A[V_, V_] = -(p.c + p.c_fluid) / p.m
        A[V_, P_] = -p.area / p.m
        for j in modeset:
            s, xc = p.x_contact[j]
            # F = -s k_c (s x - xc) - c_c v
            A[V_, X_] += -p.k_c / p.m
            A[V_, ONE_] += s * p.k_c * xc / p.m
            A[V_, V_] += -p.c_c / p.m
        A[P_, PD_] = 1.0
        return A

    def Q(self, modeset: tuple) -> list[np.ndarray]:
        """Quadratic forms of the powers: input V i, R i^2, damping, work on the fluid.

        The work on the fluid is A_p p v with p = p_src + R_chamber A_p v (the interface
        model of valves.py), i.e. A_p p_src v + c_fluid v^2.
        """
        p = self.prm

        def sym(a, b, w=1.0):
            q = np.zeros((NZ, NZ))
            q[a, b] += 0.5 * w
            q[b, a] += 0.5 * w
            return q
        if p.mode == "voltage":
            q_in = sym(D_, I_)
        else:
            q_in = sym(D_, I_, p.K_p) + sym(I_, I_, -p.K_p) + sym(Q_, I_, p.K_i)
        c_tot = p.c + p.c_c * len(modeset)
        return [q_in, sym(I_, I_, p.R), sym(V_, V_, c_tot), sym(P_, V_, p.area) + sym(V_, V_, p.c_fluid)]

    def _flow(self, modeset, h, cache=True):
        if cache:      # key on h to 12 digits: floating-point jitter of chunk lengths
            h = float(f"{h:.12g}")
        key = (modeset, h)
        if cache and key in self._cache:
            return self._cache[key]
        A = self.A(modeset)
        Phi, Ms = self.flow_and_gramians(A, self.Q(modeset), h)
        out = (Phi, Ms)
        if cache:
            if len(self._cache) > 256:
                self._cache.clear()
            self._cache[key] = out
        return out

    @staticmethod
    def flow_and_gramians(A, Qs, h):
        """Phi = expm(A h) and M_k = int_0^h expm(A^T s) Q_k expm(A s) ds, stably.

        Van Loan's block exponential is used on h0 = h / 2^n with ||A|| h0 <= 1/2 (where
        the growing expm(-A^T h0) block is harmless), then doubled n times:
        M(2h) = M(h) + Phi(h)^T M(h) Phi(h), Phi(2h) = Phi(h)^2 (only decaying factors).
        """
        nrm = float(np.linalg.norm(A, 1)) * h
        n = max(0, math.ceil(math.log2(nrm / 0.5))) if nrm > 0.5 else 0
        h0 = h / 2.0 ** n
        Phi = expm(A * h0)
        Ms = []
        for Qm in Qs:
            C = np.zeros((2 * NZ, 2 * NZ))
            C[:NZ, :NZ] = -A.T
            C[:NZ, NZ:] = Qm
            C[NZ:, NZ:] = A
            F = expm(C * h0)
            Ms.append(F[NZ:, NZ:].T @ F[:NZ, NZ:])
        Ms = np.array(Ms)
        for _ in range(n):
            Ms = Ms + np.einsum("ji,kjl,lm->kim", Phi, Ms, Phi)
            Phi = Phi @ Phi
        Ms = 0.5 * (Ms + np.transpose(Ms, (0, 2, 1)))
        return Phi, Ms

    def max_substep(self, modeset) -> float:
        """1/16 of the fastest mechanical oscillation period of the free motion.

        The undamped membrane frequency sqrt(k/m) is included so that even an overdamped
        (back-EMF dominated) response is sampled finely enough not to jump over a contact;
        the critically damped contact itself adds no oscillation.
        """
        key = ("hmax", ())
        # in contact, the critically damped penalty does not oscillate; the free mode's
        # scale is used so that the exit (and a re-entry) is still resolved
        if key not in self._cache:
            ev = np.linalg.eigvals(self.A(())[:3, :3])
            p = self.prm
            w = max(float(np.max(np.abs(ev.imag))), math.sqrt(p.k / p.m), 1e-9)
            self._cache[key] = 2 * math.pi / w / 16.0
        return self._cache[key]

    # -- stored energy and guards ---------------------------------------------------------
    def guards(self, z) -> np.ndarray:
        return np.array([s * z[X_] - xc for s, xc in self.prm.x_contact])

    def stored_energy(self, z=None) -> float:
        z = self.z if z is None else z
        p = self.prm
        e = 0.5 * p.L * z[I_] ** 2 + 0.5 * p.m * z[V_] ** 2 + 0.5 * p.k * z[X_] ** 2
        g = self.guards(z)
        e += 0.5 * p.k_c * float(np.sum(np.clip(g, 0, None) ** 2))
        return e

    def modeset(self, z) -> tuple:
        g = self.guards(z)
        act = []
        for j, (s, _) in enumerate(self.prm.x_contact):
            if g[j] > 1e-18 or (g[j] >= -1e-18 and s * z[V_] > 0):
                act.append(j)
            elif g[j] >= -1e-18 and s * z[V_] == 0 and self._closing_force(j, z) > 0:
                act.append(j)
        return tuple(act)

    def _closing_force(self, j, z):
        s, _ = self.prm.x_contact[j]
        p = self.prm
        return s * (p.Kf * z[I_] - p.k * z[X_] - p.area * z[P_])

    # -- advance --------------------------------------------------------------------------
    def advance(self, H: float, d: float, p0: float, pdot: float) -> None:
        """Advance by H with the drive d held and the pressure p0 + pdot*s."""
        z = self.z
        z[D_], z[P_], z[PD_], z[ONE_] = d, p0, pdot, 1.0
        t = 0.0
        events = 0
        while t < H * (1 - 1e-12):
            ms = self.modeset(z)
            hmax = self.max_substep(ms)
            n = max(1, math.ceil((H - t) / hmax - 1e-9))
            h = (H - t) / n          # planned once per mode: identical h -> cache hits
            Phi, Ms = self._flow(ms, h)
            event = False
            for _ in range(n):
                z1 = Phi @ z
                crossed = self._crossing(ms, z, z1)
                if crossed is None or events >= self.MAX_EVENTS:
                    self.energy += np.einsum("kij,i,j->k", Ms, z, z)
                    z = z1
                    t += h
                    continue
                event = True
                break
            if not event:
                break
            # locate the first guard sign change in (0, h) on the exact flow
            j = crossed
            s_star = self._locate(ms, z, h, j, entering=j not in ms)
            s_sign, xc = self.prm.x_contact[j]
            if s_star > 0:
                Phi_s, Ms_s = self._flow(ms, s_star, cache=False)
                self.energy += np.einsum("kij,i,j->k", Ms_s, z, z)
                z = Phi_s @ z
            # snap onto the guard (continuous state; stored contact energy 0 there)
            z[X_] = s_sign * xc
            t += s_star
            events += 1
            self.n_events += 1
            # make sure the mode actually changes: nudge by one tiny exact step if stuck
            if self.modeset(z) == ms:
                h2 = min(hmax * 1e-6, H - t)
                if h2 <= 0:
                    break
                Phi2, Ms2 = self._flow(self.modeset(z), h2, cache=False)
                self.energy += np.einsum("kij,i,j->k", Ms2, z, z)
                z = Phi2 @ z
                t += h2
        self.z = z

    def _locate(self, ms, z, h, j, entering):
        """First time in (0, h] where guard j enters (> 0) or leaves (< 0) contact.

        A 16-interval grid (powers of expm(A h/16)) brackets the first sign change; then a
        safeguarded Newton iteration on the exact flow (g' = s v is known from the state).
        """
        A = self.A(ms)
        s_sign, xc = self.prm.x_contact[j]
        N = 16
        Ph = expm(A * (h / N))
        zs = [z]
        for _ in range(N):
            zs.append(Ph @ zs[-1])
        gs = np.array([s_sign * zz[X_] - xc for zz in zs])
        bad = gs > 0 if entering else gs < 0
        k = int(np.argmax(bad[1:])) + 1 if bad[1:].any() else N
        a, b = (k - 1) * h / N, k * h / N
        za, ga, gb = zs[k - 1], gs[k - 1], gs[k]
        if not ga * gb < 0:
            return a if ga == 0 and a > 0 else b
        lo, hi, glo = 0.0, b - a, ga           # offsets from a
        s = hi * ga / (ga - gb)                # secant start
        for _ in range(40):
            zz = expm(A * s) @ za
            gv = s_sign * zz[X_] - xc
            if gv == 0 or hi - lo < 1e-15 * h + 1e-18:
                break
            if (gv > 0) == (glo > 0):
                lo, glo = s, gv
            else:
                hi = s
            dg = s_sign * zz[V_]
            s_new = s - gv / dg if dg != 0 else 0.5 * (lo + hi)
            if not lo < s_new < hi:
                s_new = 0.5 * (lo + hi)
            if abs(s_new - s) < 1e-14 * h + 1e-18:
                s = s_new
                break
            s = s_new
        return a + s

    def _crossing(self, ms, z0, z1):
        g1 = self.guards(z1)
        for j in range(len(self.prm.x_contact)):
            if j in ms:
                if g1[j] < 0:
                    return j
            elif g1[j] > 0:
                return j
        return None

    def equilibrium(self, d: float, p: float, x_prev: float = 0.0, h: float = math.inf) -> np.ndarray:
        """Static state (v = 0, di/dt = 0) for held d and p, with the contacts (quasi-static).

        With fluid damping c_fluid and a step h the force balance is taken at the step's end
        with the swept-flow pressure c_fluid (x - x_prev) / h (implicit Euler of
        c_fluid x' + k x = F: the membrane as a node compliance A_p^2 / k behind R_chamber).
        """
        prm = self.prm
        i = d / prm.R if prm.mode == "voltage" else d
        cf = prm.c_fluid / h if math.isfinite(h) else 0.0
        F = prm.Kf * i - prm.area * p + cf * x_prev
        k = prm.k + cf
        x = F / k
        for s, xc in prm.x_contact:
            if s * x > xc:
                x = (F + s * prm.k_c * xc) / (k + prm.k_c)
        z = np.zeros(NZ)
        z[I_], z[X_], z[D_], z[P_], z[ONE_] = i, x, d, p, 1.0
        if prm.mode == "current":
            z[Q_] = prm.R * i / prm.K_i          # integrator holds V = R i
        return z

    # -- continuous form --------------------------------------------------------------------
    def rhs(self, i, x, v, d, p, q=0.0):
        """(di/dt, dx/dt, dv/dt, dq/dt) of the same model, for the continuous form."""
        z = np.zeros(NZ)
        z[I_], z[X_], z[V_], z[D_], z[P_], z[ONE_], z[Q_] = i, x, v, d, p, 1.0, q
        dz = self.A(self.modeset(z)) @ z
        return dz[I_], dz[X_], dz[V_], dz[Q_]

    def coil_voltage(self, z=None) -> float:
        z = self.z if z is None else z
        if self.prm.mode == "voltage":
            return float(z[D_])
        return float(self.prm.K_p * (z[D_] - z[I_]) + self.prm.K_i * z[Q_])

"""Interleaved A/B/A/B of the main job (hold_and_ramp.yaml) with one speed change switched off (A) and on (B).

python ab.py VARIANT [--reps N] [--set KEY=VALUE ...]; VARIANT names a switch in SWITCHES.  Prints per run the wall
time of the simulation (summary.json wall_time_s), capture, levels, loss and the controller's RMS, and
the max |x - x_A| of the cell over the run between the variants (equal results: round-off)."""
import sys, tempfile, time
import numpy as np
import cosim.masters.hybrid as H
import cosim.run as R
from cosim.scenario import read_scenario
from components.control.tracker import LinearKalman

_modal = LinearKalman._modal_basis


def tracker_expm(on):
    LinearKalman._modal_basis = _modal if on else (lambda self: False)


_disc = LinearKalman._disc


def expm_perturbed(on):
    """Control run: the expm path (off) against the expm path with Phi scaled by 1 + 1e-14 (on), a
    round-off-sized change, to show how the closed loop amplifies round-off."""
    tracker_expm(False)

    def disc(self, dt):
        Phi, Qd, Gam = _disc(self, dt)
        return (Phi * (1 + 1e-14), Qd, Gam) if on else (Phi, Qd, Gam)
    LinearKalman._disc = disc


_lapack_lu = H.lapack_lu


def lapack(on):
    """The hybrid master's Radau with scipy.linalg's lu_factor/lu_solve (off) or LAPACK getrf/getrs (on)."""
    H.lapack_lu = _lapack_lu if on else (lambda solver: None)


SWITCHES = {"lapack_lu": lapack, "tracker_modal": tracker_expm, "expm_perturbed": expm_perturbed}


def main():
    variant, *rest = sys.argv[1:]
    keys = ("capture_time_s", "loss_time_s", "levels_completed", "highest_strain_rate_held_per_s", "position_error_rms_um")
    traj = {}
    reps = int(next((v for k, v in zip(rest[::2], rest[1::2]) if k == "--reps"), 2))
    sets = [v for k, v in zip(rest[::2], rest[1::2]) if k == "--set"]
    times = {}
    for rep in range(reps):
        for on in (False, True):
            SWITCHES[variant](on)
            spec, raw = read_scenario("scenarios/hold_and_ramp.yaml", sets)
            cpu = time.process_time()
            o = R.run_scenario(spec, raw, tempfile.mkdtemp(prefix="ab_"), progress=False, plots=False)
            cpu = time.process_time() - cpu
            s = o.summary
            x = np.asarray(o.arrays["transport.x"], float)
            dx = "" if on not in traj else f" max|x - x_rep0| {np.abs(x - traj[on]).max():.3g} m"
            traj.setdefault(on, x)
            times.setdefault(on, np.asarray(o.arrays["time"], float))
            if True in traj and False in traj and len(traj[True]) == len(traj[False]):
                d = np.abs(traj[True] - traj[False])
                first = times[True][np.argmax(d > 1e-9)] if np.any(d > 1e-9) else None
                dx += f" max|x_on - x_off| {d.max():.3g} m, first > 1 nm at t = {first} s"
            print(f"{variant}={'on' if on else 'off'} rep {rep}: wall {s['wall_time_s']:.2f} s cpu {cpu:.2f} s "
                  + " ".join(f"{k}={s.get(k)}" for k in keys) + dx, flush=True)


main()

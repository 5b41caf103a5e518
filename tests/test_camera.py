"""Camera sampler: timing (exposure midpoint, latency), measurements, ideal mode vs render mode."""
import math

import numpy as np
import pytest

from components.camera.camera import Camera, montage, save_stack
from components.camera.noise_model import axes_for
from components.cell.reduced import axis_deformation
from cosim.component import ParameterError


def run(cam, t_end, dt=1e-3, state=None, velocity=(0.0, 0.0)):
    """Drive the camera with a cell moving at constant velocity from `state`; record outputs."""
    state = dict(state or {})
    rec = []
    t = 0.0
    while t < t_end - 1e-12:
        x = state.get("x", 0.0) + velocity[0] * t
        y = state.get("y", 0.0) + velocity[1] * t
        cam.set_inputs({**state, "x": x, "y": y, "vx": velocity[0], "vy": velocity[1]})
        cam.do_step(t, dt)
        t += dt
        rec.append((t, cam.get_outputs()))
    return rec


def test_a_frame_is_delivered_one_latency_after_its_exposure_with_t_meas_at_mid_exposure():
    cam = Camera("cam", camera="bench_60fps", contrast="brightfield", seed=1)
    T, te = 1 / 60, cam.exposure
    rec = run(cam, 0.1, state={"x": 2e-6, "y": -3e-6, "a": 6e-6, "b": 4e-6, "angle": 0.3})
    first = next(t for t, o in rec if o["found"])
    assert first >= cam.latency - 1e-9 and first < cam.latency + 1.5e-3
    for t, o in rec:
        if o["found"]:
            k = round((o["t_meas"] - te / 2) / T)
            assert abs(o["t_meas"] - (k * T + te / 2)) < 1e-12        # an exposure midpoint
            assert t - (o["t_meas"] - te / 2) >= cam.latency - 1e-9   # never before the latency
            assert t - (o["t_meas"] - te / 2) < cam.latency + T + 1e-9
    o = rec[-1][1]
    assert abs(o["x_meas"] - 2e-6) < 0.05e-6 and abs(o["y_meas"] + 3e-6) < 0.05e-6
    assert abs(o["D_abs"] - 0.2) < 0.01 and abs(o["angle_meas"] - 0.3) < 0.05
    assert abs(o["D_meas"] - axis_deformation(6e-6, 4e-6, 0.3)) < 0.01     # signed, along x


def test_a_moving_cell_is_measured_at_the_exposure_midpoint():
    """Within 0.08 um (0.13 px): the centre error here is 44 nm with the 1 px denoising, 60 nm
    with the 2 px anti-alias filter, and points radially from the ROI centre at both: the
    illumination's vignetting tilts the cell's plateau, which shifts the half-level contour."""
    v = (150e-6, -80e-6)          # m/s, a slow drift off the stagnation point
    cam = Camera("cam", camera="bench_60fps", contrast="brightfield", seed=2)
    rec = run(cam, 0.12, state={"x": -4e-6, "y": 3e-6}, velocity=v)
    found = [o for _, o in rec if o["found"]]
    assert found
    for o in found[-3:]:
        assert abs(o["x_meas"] - (-4e-6 + v[0] * o["t_meas"])) < 0.08e-6
        assert abs(o["y_meas"] - (3e-6 + v[1] * o["t_meas"])) < 0.08e-6


def test_a_frame_shows_the_cell_at_its_exposure_midpoint_after_a_velocity_change_within_the_exposure():
    """The controller's command of t_k moves the stagnation point within frame k's exposure (the
    valves' DAC latches it 0-0.67 ms after t_k at 60 fps): the cell starts moving at 1 mm/s 0.5 ms
    into the exposure, so at the midpoint (1 ms) it is 0.5 um on.  The camera steps to its events,
    as the hybrid master does, and must image that state: extrapolating the exposure start's state
    with the velocity there (0) gives x0, 0.5 um off (the camera before s13-a; it raised the 60 fps
    loop's gain at 12-24 Hz by 11-16 %, scenarios/results/envelope.md, session 13, s13-a)."""
    cam = Camera("cam", camera="bench_60fps", contrast="brightfield", seed=4)
    T, te, x0, v = 1 / 60, cam.exposure, -2e-6, 1e-3
    t_on, t_off = 3 * T + 0.5e-3, 3 * T + te
    x_of = lambda t: x0 + v * min(max(t - t_on, 0.0), t_off - t_on)
    v_of = lambda t: v if t_on <= t < t_off else 0.0
    t, seen = 0.0, {}
    while t < 0.1:
        cam.set_inputs({"x": x_of(t), "y": 1e-6, "vx": v_of(t), "vy": 0.0, "a": 6e-6, "b": 6e-6})
        dt = min(1e-3, cam.next_event_time(t) - t)
        cam.do_step(t, dt)
        t += dt
        o = cam.get_outputs()
        if o["found"]:
            seen[round(o["t_meas"] * 1e6)] = o["x_meas"]
    t_mid = 3 * T + te / 2
    assert abs(seen[round(t_mid * 1e6)] - x_of(t_mid)) < 0.08e-6
    assert abs(x_of(t_mid) - x0) == pytest.approx(0.5e-6)
    assert abs(seen[round((2 * T + te / 2) * 1e6)] - x0) < 0.08e-6     # the frame before: at rest


def test_no_cell_in_view_is_not_found_and_outputs_hold():
    cam = Camera("cam", camera="bench_60fps", contrast="brightfield", seed=3)
    rec = run(cam, 0.06, state={"x": 200e-6, "y": 0.0})
    assert all(o["found"] == 0.0 for _, o in rec)
    ideal = Camera("cam", camera="bench_60fps", contrast="brightfield", fidelity="ideal", seed=3)
    assert all(o["found"] == 0.0 for _, o in run(ideal, 0.06, state={"x": 37e-6, "y": 0.0}))


def test_the_kodak_field_limits_the_roi_at_1000_fps():
    with pytest.raises(ParameterError):
        Camera("cam", camera="kodak_sr_1000", roi_width=128, roi_height=240)
    cam = Camera("cam", camera="kodak_sr_1000", contrast="brightfield", roi_width=128, roi_height=120)
    assert cam.sample_period == pytest.approx(1e-3)
    # the thesis (4.4): the memory holds 1092 frames of 512 x 240 at 500 fps, "around 2 seconds"
    assert cam.memory_frames == 1092 * 512 * 240 // (128 * 120)
    at_500 = Camera("cam", camera="kodak_sr_1000", contrast="brightfield", frame_rate=500.0,
                    roi_width=512, roi_height=240)
    assert at_500.memory_frames == 1092 and 1.9 < at_500.memory_frames * at_500.sample_period < 2.3


def _camera_errors(fidelity, contrast, D, n, seed, objective="zeiss_40x_0.6", dz=0.0):
    """Errors of x, y, signed D (D_meas - D) and the unsigned D_abs of n frames of one camera
    (one background, as in a run) at a fresh sub-pixel position per frame, dz out of focus."""
    a, b = axes_for(D, 5e-6)
    cam = Camera("cam", camera="bench_60fps", contrast=contrast, fidelity=fidelity, seed=seed,
                 objective=objective, roi_width=64, roi_height=64)
    out = []
    for k in range(n):
        dx, dy = np.random.default_rng(k).uniform(-1, 1, 2) * cam.renderer.p
        cam.set_inputs({"x": dx, "y": dy, "z": dz, "a": a, "b": b, "angle": 0.0})
        cam.sample(k * cam.sample_period, cam.u.copy())
        _, _, meas = cam.queue.popleft()
        assert meas is not None
        out.append((meas["x_meas"] - dx, meas["y_meas"] - dy, meas["D_meas"] - D, meas["D_abs"]))
    return np.array(out)


def _modes_agree_in_mean(r, i):
    """Signed-D means of render (r) and ideal (i) frames agree within 3 combined standard errors
    plus the background's fixed pattern of both cameras (sigma_D / sqrt(256) each)."""
    sD = r[:, 2].std()
    tol = 3 * math.hypot(sD / math.sqrt(len(r)), sD / math.sqrt(len(i))) + 3 * math.sqrt(2) * sD / 16
    assert abs(i[:, 2].mean() - r[:, 2].mean()) < tol, (i[:, 2].mean(), r[:, 2].mean(), tol)


@pytest.mark.parametrize("contrast,D", [("fluorescent", 1e-4), ("brightfield", 1e-4), ("fluorescent", 0.1),
                                        ("brightfield", 0.1)])
def test_ideal_mode_matches_render_mode_in_mean_and_spread(contrast, D):
    """Ideal (calibrated noise model) against render mode at small and large D.

    Spread: the sample std of n Gaussian values has relative s.e. 1/sqrt(2(n - 1)): 7 % for
    100 render frames, 3 % for 500 ideal ones, plus the calibration's own ~4 % (300 frames):
    ratios within [0.7, 1.4].  Mean of the signed D: :func:`_modes_agree_in_mean` (brightfield
    D = 0.1 failed it by ~0.9e-3 while the in-focus gain error was counted twice).  The
    unsigned D_abs at small D: both Rayleigh-biased alike (mean within 20 %)."""
    r = _camera_errors("render", contrast, D, 100, seed=3)
    i = _camera_errors("ideal", contrast, D, 500, seed=4)
    for k in range(3):
        assert 0.7 < i[:, k].std() / r[:, k].std() < 1.4, (k, i[:, k].std(), r[:, k].std())
    _modes_agree_in_mean(r, i)
    if D < 1e-3:
        assert 0.8 < i[:, 3].mean() / r[:, 3].mean() < 1.25


@pytest.mark.parametrize("objective,dz", [("zeiss_20x_0.5", 0.0), ("zeiss_40x_0.6", 3e-6)])
def test_ideal_mode_matches_render_mode_at_20x_and_out_of_focus(objective, dz):
    """The defocus gain table D_gain(dz) holds the in-focus gain error (0.80 at 20x, gain_error
    -0.195); the ideal mode applies it relative to focus.  Counted twice, the 20x ideal camera
    read D = 0.1 as 0.0645 where the render mode reads 0.080.  At 20x the measured radius is
    11.5 % high: the gain correction must map it back before it looks up k(R) (read at the
    measured radius, the corrected render mode was 7 % low while the ideal mode was not)."""
    r = _camera_errors("render", "brightfield", 0.1, 100, seed=3, objective=objective, dz=dz)
    i = _camera_errors("ideal", "brightfield", 0.1, 300, seed=4, objective=objective, dz=dz)
    _modes_agree_in_mean(r, i)


def _signed_D_error(contrast, R, D, n, seed):
    """Signed D errors of n render-mode frames of one camera (gain-corrected outputs) of a cell
    of radius R, deformation D along x, at a fresh sub-pixel position per frame (a 128 px ROI,
    as calibrated: in 64 px an 8 um cell's outline nears the edge and reads 1.4 % low)."""
    a, b = axes_for(D, R)
    cam = Camera("cam", camera="bench_60fps", contrast=contrast, seed=seed, roi_width=128, roi_height=128)
    e = []
    for k in range(n):
        dx, dy = np.random.default_rng(k).uniform(-1, 1, 2) * cam.renderer.p
        cam.set_inputs({"x": dx, "y": dy, "a": a, "b": b, "angle": 0.0})
        cam.sample(k * cam.sample_period, cam.u.copy())
        e.append(cam.queue.popleft()[2]["D_meas"] - D)
    return np.array(e)


@pytest.mark.parametrize("contrast,R,D", [
    ("brightfield", 3.5e-6, 0.1),
    pytest.param("brightfield", 3.5e-6, 0.03, marks=pytest.mark.slow),
    pytest.param("brightfield", 5e-6, 0.1, marks=pytest.mark.slow),
    pytest.param("brightfield", 8e-6, 0.1, marks=pytest.mark.slow),
    pytest.param("fluorescent", 4e-6, 0.1, marks=pytest.mark.slow)])
def test_the_gain_corrected_D_is_unbiased_across_cell_sizes(contrast, R, D):
    """Against the true D of the rendered cell: mean error within 3 standard errors plus the
    background's fixed pattern (sigma_D / sqrt(256)).  The uncorrected contour reads a 3.5 um
    cell ~5 % low at 40x (k(R), components.camera.noise_model): 5e-3 at D = 0.1, ~50 s.e."""
    e = _signed_D_error(contrast, R, D, 120, seed=11)
    tol = 3 * e.std() / math.sqrt(len(e)) + 3 * e.std() / 16
    assert abs(e.mean()) < tol, (e.mean(), tol)


def _held_D(fidelity, y, n, seed, D=0.022):
    """Signed D of n frames of a rigid cell (D along x) held at (0, y): one camera, one background."""
    a, b = axes_for(D, 5e-6)
    cam = Camera("cam", camera="bench_60fps", contrast="brightfield", fidelity=fidelity, seed=seed)
    out = []
    for k in range(n):
        cam.set_inputs({"x": 0.0, "y": y, "a": a, "b": b, "angle": 0.0})
        cam.sample(k * cam.sample_period, cam.u.copy())
        out.append(cam.queue.popleft()[2]["D_meas"])
    return np.array(out)


def test_a_held_cell_shifted_on_the_pixel_grid_keeps_its_D_in_both_modes():
    """The flow-correlated error of a held cell (scenarios/results/classify.md section 4): a rigid
    cell (D = 0.022, constant) measured at y = 0 and at y = 1 um (a held cell shifts by 1-3 um
    with a flow step).  With the old 1 px denoising the render mode read +1.11e-3 +- 1.2e-4
    between them (the contour's pixel-lattice error); with the 2 px anti-alias filter
    (image_analysis step 3) the difference of the means over 80 noisy frames per position is
    within 3 standard errors plus the two positions' background fixed pattern (sigma_D /
    sqrt(256) each) plus the remaining noise-free lattice error (< 1.5e-4,
    tests/test_image_analysis.py), in both modes, and the modes agree."""
    n = 80
    r0, r1 = _held_D("render", 0.0, n, seed=5), _held_D("render", 1e-6, n, seed=6)
    i0, i1 = _held_D("ideal", 0.0, n, seed=7), _held_D("ideal", 1e-6, n, seed=8)
    se = lambda u, v: math.hypot(u.std(ddof=1), v.std(ddof=1)) / math.sqrt(n)
    fixed = math.sqrt(2) * r0.std() / 16
    dr, di = r1.mean() - r0.mean(), i1.mean() - i0.mean()
    assert abs(dr) < 3 * se(r0, r1) + fixed + 1.5e-4, (dr, se(r0, r1))
    assert abs(di) < 3 * se(i0, i1) + fixed + 1.5e-4, (di, se(i0, i1))
    assert abs(di - dr) < 3 * math.hypot(se(r0, r1), se(i0, i1)) + 2 * fixed, (di, dr)


def test_frames_are_kept_saved_and_shown(tmp_path):
    cam = Camera("cam", camera="bench_60fps", contrast="brightfield", keep_last=3, keep_every=2, seed=4)
    run(cam, 0.1, state={"a": 6e-6, "b": 4e-6})
    frames = cam.frames()
    assert len(cam.last_frames) == 3 and len(cam.kept) == 3
    tif = save_stack(frames, tmp_path / "frames.tif")
    h5 = save_stack(frames, tmp_path / "run.h5", pixel_size=cam.renderer.p)
    import h5py
    import tifffile
    assert tifffile.imread(tif).shape == (len(frames), 120, 128)
    with h5py.File(h5) as f:
        assert f["camera/frames"].shape == (len(frames), 120, 128)
    png = montage(frames, tmp_path / "montage.png")
    assert png.stat().st_size > 1000


def test_a_cell_of_zero_size_is_simply_not_found():
    """An SSP runner starts every connection at 0: a = b = 0 must not crash the renderer."""
    from components.camera.camera import Camera
    cam = Camera("camera", fidelity="render")
    cam.set_input_vector(np.zeros(len(cam.u)))
    cam.do_step(0.0, 0.1)
    assert cam.get_output("found") == 0.0


@pytest.mark.parametrize("fidelity", ["ideal", "render"])
def test_a_replayed_cell_reproduces_the_recorded_camera_exactly(fidelity):
    """components.camera.replay drives a fresh camera with recorded inputs (the values at the
    end of each 1 ms step, as Gauss-Seidel hands them to the camera, stepped after transport
    and cell): with the recorded camera's parameters and seed it must give the recorded
    outputs bit for bit, a moving, turning, deforming cell (the render mode's window and
    the ideal mode's noise stream both depend on every earlier frame)."""
    from components.camera.replay import replay
    params = dict(camera="bench_60fps", contrast="brightfield", fidelity=fidelity, seed=7)
    cam = Camera("camera", **params)
    t = np.arange(0, 0.201, 1e-3)
    arrays = {"time": t, "transport.x": 3e-6 - 40e-6 * t, "transport.y": 1e-6 + 10e-6 * t,
              "transport.z": 0.0 * t, "transport.vx": -40e-6 + 0 * t, "transport.vy": 10e-6 + 0 * t,
              "cell.a": 5.2e-6 + 2e-6 * t, "cell.b": 5e-6 - 1e-6 * t, "cell.angle": 0.4 - 2 * t}
    rec = {n: [cam.get_output(n)] for n in cam.output_names()}
    for i in range(len(t) - 1):
        cam.set_inputs({k: arrays[ref][i + 1] for k, ref in
                        {"x": "transport.x", "y": "transport.y", "z": "transport.z", "vx": "transport.vx",
                         "vy": "transport.vy", "a": "cell.a", "b": "cell.b", "angle": "cell.angle"}.items()})
        cam.do_step(t[i], t[i + 1] - t[i])
        for n, v in cam.get_outputs().items():
            rec[n].append(v)
    out = replay(arrays, params)
    assert np.sum(np.asarray(rec["found"])) >= 9
    for n, v in rec.items():
        np.testing.assert_array_equal(out[f"camera.{n}"], v, err_msg=n)
    other = replay(arrays, {**params, "seed": 8})
    assert not np.array_equal(other["camera.D_abs"], out["camera.D_abs"])

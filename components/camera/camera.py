"""Camera sampler of the cell stretcher: frames at the frame rate, analysed after a latency.

Sources: thesis 4.3.6 (60 fps camera in the control loop), 4.4 (optics and Kodak SR camera,
field and memory limits, exposure down to 1/20000 s), 4.4.4 / appendix K (analysis),
appendix C (15 fps AxioCam, 20 ms exposure); data in components/data/cameras.yaml.

Timing.  Frame k is exposed over [t_k, t_k + t_exp], t_k = k / f_frame.  The camera is
sampled at the exposure midpoint t_k + t_exp / 2 (``sample_offset``) and images the cell's state
there (its inputs at that instant; the sample only reads them, ``reads_at_samples``: the hybrid
master hands them over from its solver's dense output without stopping there, the other masters
step the camera there as at any event); the renderer integrates
the position over the exposure about it (motion blur, constant velocity v, the inputs vx, vy or,
if those are zero, the master's input derivatives).  Not the state at t_k extrapolated by
v(t_k) t_exp / 2: the controller's command of t_k moves the stagnation point within the
exposure (the valves' DAC latches it 0-0.67 ms after t_k at 60 fps, the membranes follow in
~0.1 ms), which v(t_k) does not know; the extrapolation put e t_exp / 2 (s_{k-1} - s_{k-2}) more
in each frame (s the commanded stagnation-point shift), which raised the 60 fps loop's gain at
12-24 Hz by 11-16 % over the delayed-saddle model the controller is designed on (identified in
closed loop at 44 and 50 1/s; scenarios/results/envelope.md, session 13, s13-a).  The measurement is delivered,
i.e. the outputs change, at t_k + latency (latency = one frame period if the camera's is 0,
never less than t_exp); t_meas is the exposure midpoint of the delivered frame.  Until the
first delivery found = 0.  When the cell is not found the position outputs hold the last
found values and found = 0.

Fidelity.  ``render``: every frame is rendered (components.camera.render) and analysed
(components.camera.image_analysis), in a window around the last measured centre once the cell has
been found (the analysis falls back to the full frame if the cell is not in the window);
a frame without a window (no cell found in the last) is first drawn as 4 x 4 bin sums and
made and analysed only if a bin excess could hold a cell (:class:`Prescan`: a cell-free frame
then costs the bins' draws instead of the ROI's); a frame the cell's light misses altogether
(its patch outside the ROI: the frames before the cell arrives) is not drawn unless it is kept,
and is not found: the analysis finds a cell only at a denoised peak above 10 sigma_d
(image_analysis step 4), which Gaussian tails put below 1e-18 per frame for the sensor noise
alone (0 full-analysis false alarms in 2600 cell-free frames, scenarios/results/bench/i14_s9c),
so only the random stream differs (issue 14, session 13: 222 of the main job's 961 frames);
the cell's expected image comes from its cached pixel-integrated profile (render.CellProfile:
rebuilt when the shape moves its boundary by more than 3e-4 px, exact in position and motion);
the window's expected image, shot noise (exact Poisson, from the seeded generator), read noise
and ADC are one compiled call (render.Renderer.window_frame, components.camera.compiled_frame).
``ideal``: no image; the measurement is the truth at the
exposure midpoint plus the render mode's error, calibrated across D per objective / camera /
contrast (components.camera.noise_model, components/data/camera_noise.json); the cell is found
when its blurred outline lies inside the ROI.  In focus and in brightfield, the pixel-lattice part of the error
(a deterministic function of the cell's sub-pixel position and shape; 1.0e-4 in D with the
2 px anti-alias filter, image_analysis step 3) is taken exactly from the noise-free expected
frame, so a held cell that shifts with the flow sees the same error in both modes.
``shape_method`` / ``sigma_denoise`` choose the render mode's analysis (ideal mode is
calibrated for the default, contour with 2 px).  Ideal mode omits the biases of defocus and the render
mode's outliers.

Deformation outputs (both modes, one estimator): ``D_meas`` is the thesis's signed D along
the flow axes, (X - Y)/(X + Y) with X along the outlet axis (image_analysis step 9); the
unsigned (a - b)/(a + b) is ``D_abs`` and the orientation ``angle_meas`` (secondary: D_abs is
Rayleigh-biased, mean 1.25 sigma_D, at D ~ 0).  With ``gain_correction`` (default) the
measured radius sqrt(a b) is mapped to the true one through its calibrated bias and both D
are divided by the contour's calibrated gain 1 + k(R) there (noise_model.ContourGain:
k = -9.6 / -2.2 / -0.5 % at R = 3 / 4 / 5 um, 40x brightfield; -19.5 % at 5 um with the 20x),
the axes following, so that D_meas is unbiased across cell sizes; a set-up without a
calibration is not corrected.  Background: the mean of
``background_frames`` cell-free frames (default 256: its fixed pattern, sigma_D / sqrt(N_bg)
in D, is ~4.5e-4 fluorescent / 6.5e-5 brightfield at 60 fps; a per-cell zero-flow baseline
removes it, components.studies.classify).

Focus.  The focal plane is ``z_focus``; with ``focus_on_arrival`` the operator refocuses once,
on the cell's depth when it first enters the ROI (a sedimenting cell then drifts out of
focus: the rendered D shrinks, ideal mode applies the calibrated defocus gain);
``focus_tracking`` is an ideal autofocus that keeps the cell in the focal plane.

Memory.  The Kodak SR records to memory (memory_pixels / ROI area frames); with
``enforce_memory`` the camera stops delivering (found = 0) once the memory is full.
"""
from __future__ import annotations

import math
from collections import deque
from pathlib import Path

import numpy as np
import yaml

from cosim.component import DiscreteComponent, ParameterError
from cosim.variables import input, output, parameter

from components.camera import compiled_analysis, compiled_frame, noise_model
from components.camera.centre_fit import CentreFitter
from components.camera.image_analysis import Measurement, analyse, analysis_window
from components.camera.optics import Objective
from components.camera.render import CellState, Renderer, SceneParams, SensorParams
from components.cell.reduced import axis_deformation

DATA = Path(__file__).resolve().parents[1] / "data"


def load_catalogue() -> dict:
    with open(DATA / "cameras.yaml") as fh:
        return yaml.safe_load(fh)


def make_renderer(objective: str = "zeiss_40x_0.6", camera: str = "bench_60fps",
                  contrast: str = "fluorescent", exposure: float | None = None,
                  roi: tuple[int, int] = (128, 128), roi_centre=(0.0, 0.0), z_focus: float = 0.0,
                  scene: dict | None = None, sensor: dict | None = None) -> Renderer:
    """A :class:`Renderer` for catalogue entries (cameras.yaml)."""
    cat = load_catalogue()
    if objective not in cat["objectives"]:
        raise ParameterError("objective", objective, f"unknown objective, one of {list(cat['objectives'])}")
    if camera not in cat["cameras"]:
        raise ParameterError("camera", camera, f"unknown camera, one of {list(cat['cameras'])}")
    o, c = cat["objectives"][objective], cat["cameras"][camera]
    ob = Objective(magnification=o["magnification"], na=o["na"], wavelength=o["wavelength"],
                   n_immersion=o["n_immersion"], n_sample=cat["n_sample"],
                   pixel_pitch=c["pixel_pitch"], binning=c.get("binning", 1))
    sn = SensorParams(width=int(roi[0]), height=int(roi[1]), full_well=c["full_well"],
                      read_noise=c["read_noise"], bits=c["bits"], **(sensor or {}))
    sc = SceneParams(contrast=contrast, z_focus=z_focus, **(scene or {}))
    return Renderer(objective=ob, sensor=sn, scene=sc,
                    exposure=c["exposure"] if exposure is None else exposure, roi_centre=tuple(roi_centre))


class Camera(DiscreteComponent):
    """Camera + image analysis sampler (see the module docstring)."""

    reads_at_samples = True      # a frame's outputs change at its delivery, not at its exposure

    variables = (
        parameter("objective", "", "zeiss_40x_0.6", "objective in cameras.yaml", type="string"),
        parameter("camera", "", "bench_60fps", "camera in cameras.yaml", type="string"),
        parameter("fidelity", "", "render", "render | ideal", type="string"),
        parameter("contrast", "", "fluorescent", "fluorescent | brightfield", type="string"),
        parameter("frame_rate", "1/s", 0.0, "0 = the camera's", min=0.0, max=1e6),
        parameter("exposure", "s", 0.0, "0 = the camera's", min=0.0, max=1.0),
        parameter("latency", "s", 0.0, "0 = camera's, else one frame period", min=0.0, max=1.0),
        parameter("roi_width", "px", 128.0, "ROI columns", min=16.0, max=4096.0),
        parameter("roi_height", "px", 120.0, "ROI rows", min=16.0, max=4096.0),
        parameter("roi_x", "m", 0.0, "ROI centre x", min=-5e-3, max=5e-3),
        parameter("roi_y", "m", 0.0, "ROI centre y", min=-5e-3, max=5e-3),
        parameter("z_focus", "m", 0.0, "focal plane z", min=-1e-3, max=1e-3),
        parameter("focus_on_arrival", "", 0.0, "1 = refocus once on the cell when it first enters "
                  "the ROI (the operator; it then sinks out of focus)", min=0.0, max=1.0),
        parameter("focus_tracking", "", 0.0, "1 = autofocus: the focal plane follows the cell's z "
                  "every frame", min=0.0, max=1.0),
        parameter("edge_level", "", 0.5, "contour level between background and plateau", min=0.01, max=0.99),
        parameter("shape_method", "", "contour", "contour | moments (image_analysis)", type="string"),
        parameter("centre_method", "", "contour", "contour | fit: the centre outputs from the contour's "
                  "ellipse or from the least-squares fit of the image model (centre_fit)", type="string"),
        parameter("sigma_denoise", "px", 2.0, "Gaussian denoising (anti-alias) before the contour", min=0.0, max=6.0),
        parameter("phi_cell", "1/(s*m^2)", 0.0, "fluorescent cell photon rate (0 = default)", min=0.0, max=1e24),
        parameter("gain_correction", "", 1.0, "1 = divide D by the contour's calibrated gain "
                  "1 + k(R) at the measured radius (noise_model.ContourGain)", min=0.0, max=1.0),
        parameter("seed", "", 0.0, "noise seed", min=0, max=4294967295),
        parameter("keep_last", "", 0.0, "keep the last N frames (render mode)", min=0.0, max=1e6),
        parameter("keep_every", "", 0.0, "keep every k-th frame (render mode, 0 = none)", min=0.0, max=1e6),
        parameter("background_frames", "", 256.0, "cell-free frames averaged into the background",
                  min=1.0, max=1e6),
        parameter("enforce_memory", "", 0.0, "1 = stop when the camera memory is full", min=0.0, max=1.0),
        input("x", "m", 0.0, "cell centre x"),
        input("y", "m", 0.0, "cell centre y"),
        input("z", "m", 0.0, "cell centre z"),
        input("a", "m", 5e-6, "semi-axis a"),
        input("b", "m", 5e-6, "semi-axis b"),
        input("angle", "rad", 0.0, "angle of a from +x"),
        input("vx", "m/s", 0.0, "cell velocity x (motion blur)"),
        input("vy", "m/s", 0.0, "cell velocity y (motion blur)"),
        output("x_meas", "m", 0.0, "measured centre x"),
        output("y_meas", "m", 0.0, "measured centre y"),
        output("D_meas", "", 0.0, "measured signed Taylor deformation (X - Y)/(X + Y), X along x"),
        output("found", "", 0.0, "1 if the delivered frame has a cell"),
        output("t_meas", "s", 0.0, "exposure midpoint of the delivered frame"),
        output("a_meas", "m", 0.0, "measured semi-major axis"),
        output("b_meas", "m", 0.0, "measured semi-minor axis"),
        output("angle_meas", "rad", 0.0, "measured angle of a from +x"),
        output("D_abs", "", 0.0, "measured unsigned deformation (a - b)/(a + b)"),
    )

    def setup(self):
        p = self.p
        if p.fidelity not in ("render", "ideal"):
            raise ParameterError("fidelity", p.fidelity, "must be 'render' or 'ideal'")
        if p.shape_method not in ("contour", "moments"):
            raise ParameterError("shape_method", p.shape_method, "must be 'contour' or 'moments'")
        if p.centre_method not in ("contour", "fit"):
            raise ParameterError("centre_method", p.centre_method, "must be 'contour' or 'fit'")
        if p.contrast not in ("fluorescent", "brightfield"):
            raise ParameterError("contrast", p.contrast, "must be 'fluorescent' or 'brightfield'")
        cat = load_catalogue()
        if p.camera not in cat["cameras"]:
            raise ParameterError("camera", p.camera, f"unknown camera, one of {list(cat['cameras'])}")
        cam = cat["cameras"][p.camera]
        self.frame_rate = p.frame_rate or cam["frame_rate"]
        self.exposure = p.exposure or cam["exposure"]
        fields = [f for f in cam["fields"] if f["max_rate"] >= self.frame_rate - 1e-9]
        if not fields:
            raise ParameterError("frame_rate", self.frame_rate, f"above the {p.camera}'s maximum rate")
        field = min(fields, key=lambda f: f["max_rate"])
        W, H = int(p.roi_width), int(p.roi_height)
        if W > field["width"] or H > field["height"]:
            raise ParameterError("roi_width", (W, H), f"ROI exceeds the {field['width']}x{field['height']} "
                                 f"field of the {p.camera} at {self.frame_rate:g} fps (4.4)")
        if self.exposure < cam["exposure_min"] - 1e-15 or self.exposure > 1.0 / self.frame_rate + 1e-12:
            raise ParameterError("exposure", self.exposure, "outside [exposure_min, frame period]")
        self.sample_period = 1.0 / self.frame_rate
        self.sample_offset = 0.5 * self.exposure          # sampled at the exposure midpoint
        self.latency = max(p.latency or cam["latency"] or self.sample_period, self.exposure)
        self.memory_frames = (cam["memory_pixels"] // (W * H)) if cam["memory_pixels"] else 0
        scene = {"phi_cell": p.phi_cell} if p.phi_cell > 0 else None
        self.renderer = make_renderer(p.objective, p.camera, p.contrast, self.exposure, (W, H),
                                      (p.roi_x, p.roi_y), p.z_focus, scene=scene)
        self.rng = np.random.default_rng(int(p.seed))
        self.calibration = noise_model.load(noise_model.noise_key(p.objective, p.camera, p.contrast))
        self.contour_gain = noise_model.ContourGain(self.calibration)
        self.background = None
        if p.fidelity == "render":
            self.background = self.renderer.background_frame(self.rng, int(p.background_frames))
            self.renderer.cached_map = True     # the cell's image from its cached profile
            self.prescan = Prescan(self.renderer)
            compiled_analysis.library()         # built or loaded at set-up, not in the first frame
            compiled_frame.library()
            self.centre_fitter = CentreFitter(self.renderer) if p.centre_method == "fit" else None
        else:
            if p.centre_method != "contour":
                raise ParameterError("centre_method", p.centre_method, "ideal mode is calibrated for the contour's centre")
            if p.shape_method != "contour" or p.sigma_denoise != 2.0:   # what the noise model was calibrated with
                raise ParameterError("shape_method" if p.shape_method != "contour" else "sigma_denoise",
                                     p.shape_method if p.shape_method != "contour" else p.sigma_denoise,
                                     "ideal mode is calibrated for the default analysis (contour, 2 px)")
            self.noise = self._noise_model()
        self.queue: deque = deque()
        self.focused = False
        self.frames_taken = 0
        self.last_frames: deque = deque(maxlen=int(p.keep_last) or None) if p.keep_last else None
        self.kept: list = []
        self.last_measurement: Measurement | None = None
        self._out = {"x_meas": 0.0, "y_meas": 0.0, "D_meas": 0.0, "found": 0.0, "t_meas": 0.0,
                     "a_meas": 0.0, "b_meas": 0.0, "angle_meas": 0.0, "D_abs": 0.0}

    def _noise_model(self) -> noise_model.NoiseModel:
        key = noise_model.noise_key(self.p.objective, self.p.camera, self.p.contrast)
        entry = self.calibration
        if entry is None:
            raise ParameterError("fidelity", "ideal", f"no noise calibration for {key} in "
                                 f"{noise_model.NOISE_FILE.name}; run python -m components.camera.noise_model")
        # the exact lattice error is verified against render mode for brightfield only (a
        # fluorescent full-device level read a 4e-3 bias with it: not understood, left out)
        lattice = noise_model.LatticeError(self.renderer) if self.p.contrast == "brightfield" else None
        return noise_model.NoiseModel(entry, self.rng, int(self.p.background_frames), lattice)

    # ---- sampling -------------------------------------------------------------------------
    def sample(self, t_k, u):
        """Frame k, exposed from t_k; ``u`` the cell's state at the exposure midpoint (_do_step)."""
        x, y, z, a, b, ang, vx, vy = u
        if vx == 0.0 and vy == 0.0:
            vx, vy = self.du[0], self.du[1]
        te = self.exposure
        self.frames_taken += 1
        t_mid = t_k + te / 2
        if self.p.enforce_memory and self.memory_frames and self.frames_taken > self.memory_frames:
            meas = None
        elif min(a, b) <= 0.0:
            meas = None  # no cell to image (an SSP runner starts every connection at 0)
        else:
            cell = CellState(x, y, z, max(a, b), min(a, b),
                             ang if a >= b else ang + math.pi / 2, vx, vy)
            if self.p.focus_tracking:
                self.renderer.scene.z_focus = z
            elif self.p.focus_on_arrival and not self.focused and self._in_view(
                    CellState(cell.x, cell.y, self.renderer.scene.z_focus, cell.a, cell.b)):
                self.renderer.scene.z_focus = z      # the operator focuses on the arriving cell
                self.focused = True
            meas = self._render(cell, t_mid) if self.p.fidelity == "render" else self._ideal(cell)
            if meas is not None and self.p.gain_correction:
                meas = self._gain_corrected(meas)
        self.queue.append((t_k + self.latency, t_mid, meas))

    def _gain_corrected(self, m: dict) -> dict:
        """The measurement with its radius mapped to the true one and D divided by the
        contour's calibrated gain at that radius (module docstring, Deformation outputs)."""
        cg = self.contour_gain
        R = cg.true_radius(math.sqrt(m["a_meas"] * m["b_meas"]))
        D_abs = min(m["D_abs"] / (1.0 + cg.k(R)), 0.999)
        a, b = noise_model.axes_for(D_abs, R)
        return {**m, "D_abs": D_abs, "a_meas": a, "b_meas": b,
                "D_meas": axis_deformation(a, b, m["angle_meas"])}

    def _render(self, cell: CellState, t_mid: float) -> dict | None:
        r = self.renderer
        last, hint, window = self.last_measurement, None, 32
        if last is not None and last.found:
            # analyse a window around the last measured centre (image_analysis falls back to the
            # full frame when the cell is not found there)
            hint = (last.x, last.y)
            step = math.hypot(cell.vx, cell.vy) * self.sample_period / r.p
            window = window_half_width(last.a, step, r.objective.psf_sigma / r.p, self.p.sigma_denoise)
        keep = self.last_frames is not None or self.p.keep_every
        every = int(self.p.keep_every)
        kept_every = bool(every) and (self.frames_taken - 1) % every == 0    # this frame joins ``kept``
        win = analysis_window((r.sensor.height, r.sensor.width), hint, window)
        dark = win is None and r.light_misses(cell)
        m = None
        if dark and self.last_frames is None and not kept_every:
            # the cell's light misses the ROI: a cell-free frame, not drawn (module docstring, Fidelity)
            m, frame = Measurement(False, "no_light"), None
        elif win is None:               # the whole ROI: its bin sums first (Prescan)
            sums, pixels = r.draw_binned(None if dark else r.expected(cell), self.rng, Prescan.BIN)
            if self.prescan.fires(sums):
                frame, complete = pixels(), None
            else:
                m = Measurement(False, "prescan")
                frame = pixels() if keep else None
        else:
            frame, complete = self._frame(cell, win)
        if m is None:
            m = analyse(frame, self.background, polarity=r.polarity, edge_level=self.p.edge_level,
                        psf_sigma_px=r.objective.psf_sigma / r.p, hint=hint, search_window=window,
                        method=self.p.shape_method, sigma_denoise=self.p.sigma_denoise, complete=complete)
            if complete is not None and keep:
                complete()
        self.last_measurement = m
        if self.last_frames is not None:
            self.last_frames.append((t_mid, frame, m))
        if kept_every:
            self.kept.append((t_mid, frame, m))
        if not m.found:
            if self.centre_fitter is not None:
                self.centre_fitter.reset()
            return None
        col, row = m.x, m.y
        if self.centre_fitter is not None:
            R = self.contour_gain.true_radius(math.sqrt(m.a * m.b) * r.p)
            fit = self.centre_fitter.fit(frame, self.background, col, row, *noise_model.axes_for(m.D, R),
                                         -m.angle)
            if fit is not None:         # else the contour's centre (patch off the frame, fit left its basin)
                col, row = fit.col, fit.row
        xo, yo = r.to_object(col, row)
        return {"x_meas": float(xo), "y_meas": float(yo), "D_meas": m.D_x, "D_abs": m.D,
                "a_meas": m.a * r.p, "b_meas": m.b * r.p, "angle_meas": _wrap(-m.angle)}

    def _frame(self, cell: CellState | None, win):
        """The frame of ``cell`` with only the analysis window's pixels rendered and made (shot
        and read noise are independent per pixel, so the window's pixels have the same
        statistics either way), and ``complete()``, which makes the others once (the analysis'
        fallback, a kept frame).  The sensor noise of the full 256 x 240 frame was 22-25 % of a
        rendered main job."""
        r = self.renderer
        frame = np.zeros((r.sensor.height, r.sensor.width), np.uint16)
        frame[win] = r.window_frame(cell, win, self.rng)
        done = []

        def complete():
            if not done:
                outside = np.ones(frame.shape, bool)
                outside[win] = False
                frame[outside] = r.digitise(r.expected(cell)[outside], self.rng)
                done.append(True)
        return frame, complete

    def _in_view(self, cell: CellState) -> bool:
        """Whether the blurred outline of the cell lies inside the ROI."""
        r = self.renderer
        ob = r.objective
        rho = ob.defocus_radius(cell.z - r.scene.z_focus)
        reach = (cell.a + rho + 0.5 * math.hypot(cell.vx, cell.vy) * self.exposure + 4 * ob.psf_sigma
                 + 2 * r.p) / r.p
        col, row = r.to_pixel(cell.x, cell.y)
        W, H = r.sensor.width, r.sensor.height
        return reach < col < W - 1 - reach and reach < row < H - 1 - reach

    def _ideal(self, cell: CellState) -> dict | None:
        r, n = self.renderer, self.noise
        if not n.usable:                # the render mode never finds a cell with this set-up
            return None
        if not self._in_view(cell):
            return None
        dz = cell.z - r.scene.z_focus
        if not n.visible(dz):
            return None
        m = n.measure(cell.x, cell.y, cell.a, cell.b, cell.angle, dz)
        m["angle_meas"] = _wrap(m["angle_meas"])
        return m

    # ---- delivery -------------------------------------------------------------------------------
    def _do_step(self, t, dt):
        """Frames whose exposure midpoint is in [t, t + dt) (DiscreteComponent), then the
        deliveries due by t + dt."""
        status = super()._do_step(t, dt)
        eps = 1e-9 * self.sample_period
        while self.queue and self.queue[0][0] <= t + dt + eps:
            _, t_mid, meas = self.queue.popleft()
            self._out["t_meas"] = t_mid
            if meas is None:
                self._out["found"] = 0.0
            else:
                self._out.update(meas)
                self._out["found"] = 1.0
        return status

    def next_event_time(self, t):
        """The next exposure midpoint or delivery after t."""
        nxt = super().next_event_time(t)
        if self.queue and self.queue[0][0] > t:
            nxt = min(nxt, self.queue[0][0])
        return nxt

    def output_event_time(self, t):
        """The next delivery after t: frame k's at k T + latency (``sample`` queues it there)."""
        T, L = self.sample_period, self.latency
        k = max(math.floor((t - L) / T + 1e-9) + 1, 0)
        return k * T + L

    def _update_outputs(self):
        if hasattr(self, "_out"):
            self.y[:] = [self._out[k] for k in self.output_names()]

    def frames(self) -> list:
        """Kept frames as (t_mid, frame, Measurement): every k-th, then the last N."""
        return list(self.kept) + (list(self.last_frames) if self.last_frames is not None else [])


class Prescan:
    """Whether a frame analysed on the whole ROI (no cell found in the last frame) can hold a
    cell, from its electrons summed over BIN x BIN bins (Renderer.draw_binned: drawn without
    the pixels, which are made, and the frame analysed, only when it fires).

    A computational shortcut, not a model of the device: it skips frames whose light shows no
    excess over the cell-free expectation that the analysis could find.  Statistic: d =
    s (N_bin - E_bin), s the polarity, E_bin the cell-free frame's expected electrons per bin
    (the background frame in DN is no reference here: at 60 fps fluorescent the background is
    0.23 DN per pixel, and rounding and clipping at 0 bias it); summed over 2 x 2 neighbouring
    bins (8 x 8 px: a cell straddling bin borders stays in one sum), against its standard
    deviation sqrt(sum (E_bin + n sigma_read^2)).  It fires when any sum exceeds SIGMA = 5
    standard deviations: Gaussian tails give ~1e-3 firings per cell-free 256 x 240 frame.
    A cell the analysis can find (denoised peak above 10 sigma_d, image_analysis step 4:
    per-pixel signal >= 1.4 sigma with the 2 px filter) puts >= 5.6 sigma into an 8 x 8 sum it
    half covers; the main job's cell ~60 sigma.  What it changes is measured: the frames on
    which the analysis finds a cell and the pre-scan does not fire (misses, cell in view;
    false alarms the pre-scan removes, cell-free), scenarios/results/bench/i14_s9c/README.md."""

    BIN = 4
    SIGMA = 5.0

    def __init__(self, renderer: Renderer):
        sn = renderer.sensor
        self.polarity = renderer.polarity
        self.expected = _bin_sums(renderer.expected(None), self.BIN)
        var = self.expected + _bin_sums(np.full(renderer.expected(None).shape, sn.read_noise ** 2), self.BIN)
        self.threshold = self.SIGMA * np.sqrt(_pair_sums(var))

    def fires(self, sums: np.ndarray) -> bool:
        return bool((_pair_sums(self.polarity * (sums - self.expected)) > self.threshold).any())


def _bin_sums(a: np.ndarray, b: int) -> np.ndarray:
    """Sums over b x b bins (those at a side the array does not fill hold fewer elements)."""
    H, W = a.shape
    pad = np.zeros((-(-H // b) * b, -(-W // b) * b))
    pad[:H, :W] = a
    return pad.reshape(pad.shape[0] // b, b, pad.shape[1] // b, b).sum(axis=(1, 3))


def _pair_sums(a: np.ndarray) -> np.ndarray:
    """Sums over the 2 x 2 neighbourhoods of a."""
    return a[:-1, :-1] + a[1:, :-1] + a[:-1, 1:] + a[1:, 1:]


def window_half_width(a_px: float, step_px: float, psf_sigma_px: float, sigma_denoise_px: float) -> int:
    """Half-width (px) of the render mode's analysis window around the last measured centre:

        h = ceil(2 a + 4 sigma_psf + 3 sigma_d + step + 1)

    a the last measured semi-major axis (its contour already includes a defocus blur's
    widening), 4 sigma_psf the PSF's reach beyond the outline, 3 sigma_d the reach of the
    denoising filter (image_analysis step 3, truncated at 3 sigma: the denoised image at the
    contour is then the full frame's), step the cell's motion in one frame, 1 px the rounding
    of the centre; the second a keeps the blurred cell to ~11 % of the window, so that the
    window's median (the background level) is the background's.  Main job (40x, 5 um cell,
    sigma_psf 0.29 px, sigma_d 2 px): h = 25, a 51 x 51 window of the 256 x 240 frame."""
    return int(math.ceil(2.0 * a_px + 4.0 * psf_sigma_px + 3.0 * sigma_denoise_px + step_px + 1.0))


def _wrap(angle: float) -> float:
    return (angle + math.pi / 2) % math.pi - math.pi / 2


# ---- saving and showing frames ---------------------------------------------------------------
def save_stack(frames: list, path: str | Path, pixel_size: float | None = None) -> Path:
    """Save a frame stack: ``.h5`` (dataset ``frames`` + ``t``) or ``.tif`` (tifffile)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    stack = np.stack([f for _, f, _ in frames]).astype(np.uint16)
    t = np.array([tm for tm, _, _ in frames])
    if path.suffix in (".h5", ".hdf5"):
        import h5py
        with h5py.File(path, "a") as h5:
            for k in ("camera/frames", "camera/t"):
                if k in h5:
                    del h5[k]
            ds = h5.create_dataset("camera/frames", data=stack, compression="gzip")
            h5.create_dataset("camera/t", data=t)
            if pixel_size:
                ds.attrs["pixel_size_m"] = pixel_size
    else:
        import tifffile
        tifffile.imwrite(path, stack, metadata={"axes": "TYX"})
    return path


def montage(frames: list, path: str | Path, ncols: int = 4, title: str = "") -> Path:
    """PNG montage of frames with the fitted ellipse (red) and the boundary level overlaid."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Ellipse
    n = len(frames)
    ncols = min(ncols, max(n, 1))
    nrows = max(1, math.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(3 * ncols, 3 * nrows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, (t, frame, m) in zip(axes.ravel(), frames):
        ax.imshow(frame, cmap="gray", interpolation="nearest")
        if m is not None and m.found:
            ax.add_patch(Ellipse((m.x, m.y), 2 * m.a, 2 * m.b, angle=math.degrees(m.angle),
                                 fill=False, color="r", lw=1))
            ax.set_title(f"t={t * 1e3:.1f} ms D_x={m.D_x:+.4f}", fontsize=8)
        else:
            ax.set_title(f"t={t * 1e3:.1f} ms not found", fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path

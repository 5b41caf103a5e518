"""The tuner's design latency is the camera's: the age of the position a frame shows when its
command acts (issue 16, session 12).

The camera (components/camera/camera.py) delivers frame k, exposed over [t_k, t_k + t_exp], at
t_k + L (L = its latency, one frame period when 0, never below t_exp) and reports the position
at the exposure midpoint, so the law acts on a position L - t_exp / 2 old: 15.67 ms with the
60 fps bench camera's 2 ms exposure, where the robust rows of session 11 were designed for T.
The expected values here are computed from the camera catalogue, not from the tuner.
"""
import math
from pathlib import Path

import pytest
import yaml

from components.control.tuning import design_from_scenario, measurement_latency

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "hold_and_ramp.yaml"
CAMERA = yaml.safe_load((ROOT / "components" / "data" / "cameras.yaml").read_text())["cameras"]["bench_60fps"]


def test_the_frame_is_its_latency_less_half_its_exposure_old():
    T = 1.0 / 60.0
    assert math.isclose(measurement_latency(T, 2e-3), T - 1e-3, rel_tol=1e-12)
    assert math.isclose(measurement_latency(T, 0.0), T, rel_tol=1e-12)
    assert math.isclose(measurement_latency(T, 2e-3, 5e-3), 4e-3, rel_tol=1e-12)       # a camera latency of 5 ms
    assert math.isclose(measurement_latency(T, 2e-3, 1e-3), 1e-3, rel_tol=1e-12)       # latency never below t_exp
    with pytest.raises(ValueError):
        measurement_latency(T, 1.1 * T)


def test_the_tuner_takes_the_scenarios_camera_exposure(tmp_path):
    T = 1.0 / float(CAMERA["frame_rate"])
    d, _, _ = design_from_scenario(SCENARIO)
    assert math.isclose(d.frame_period, T, rel_tol=1e-12)
    assert math.isclose(d.latency, T - 0.5 * float(CAMERA["exposure"]), rel_tol=1e-9)
    doc = yaml.safe_load(SCENARIO.read_text())
    doc["components"]["camera"]["parameters"]["exposure"] = "8 ms"
    (tmp_path / "long_exposure.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    d8, _, _ = design_from_scenario(tmp_path / "long_exposure.yaml")
    assert math.isclose(d8.latency, T - 4e-3, rel_tol=1e-9)
    d500, _, _ = design_from_scenario(SCENARIO, frame_rate=500.0, exposure=5e-5)   # --frame-rate, --exposure
    assert math.isclose(d500.latency, 2e-3 - 2.5e-5, rel_tol=1e-9)
    with pytest.raises(ValueError, match="exposure"):      # another camera at 500 fps: its exposure is not known
        design_from_scenario(SCENARIO, frame_rate=500.0)

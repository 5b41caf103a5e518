"""`cosim bench` writes bench.json and everything else inside --out, nothing outside it."""
import json
from pathlib import Path

import pytest

from components.studies import benchmarks

REPO = Path(__file__).resolve().parents[1]


def _tree(root: Path) -> set:
    return {(p, p.stat().st_mtime_ns) for p in root.rglob("*") if p.is_file()} if root.exists() else set()


@pytest.mark.slow
def test_bench_writes_only_inside_out(tmp_path):
    before = _tree(REPO / "fmus" / "build")
    result = benchmarks.bench(quick=True, out=tmp_path / "bench", target=1e-3, log=lambda *a: None, only=["fmu"])
    assert _tree(REPO / "fmus" / "build") == before
    data = json.loads((tmp_path / "bench" / "bench.json").read_text())
    assert data["command"].endswith(str(tmp_path / "bench"))
    assert "ratio_fmu_over_native" in result["extra"]["fmu"], result["extra"]["fmu"]
    assert list((tmp_path / "bench" / "fmus").glob("*.fmu"))


def test_equal_error_time_interpolates_log_log():
    rows = [{"error": 1e-2, "wall_s": 1.0}, {"error": 1e-4, "wall_s": 100.0}]
    w, note = benchmarks.equal_error_time(rows, 1e-3)
    assert w == pytest.approx(10.0) and note == ""
    w, note = benchmarks.equal_error_time(rows, 1e-5)
    assert w != w and "never below" in note


def test_trajectory_error_is_the_rms_distance_up_to_the_first_loss():
    """A run offset by (3, 4) um from the reference until its loss at t = 0.5 s, then far off:
    RMS distance 5 um over the common window; the part after the loss does not count."""
    import numpy as np
    t = np.linspace(0.0, 1.0, 101)
    ref = {"time": t, "transport.x": np.zeros_like(t), "transport.y": np.zeros_like(t),
           "controller.lost": np.zeros_like(t)}
    lost = (t >= 0.5).astype(float)
    x = np.where(t < 0.5, 3e-6, 1e-3)
    run = {"time": t, "transport.x": x, "transport.y": np.full_like(t, 4e-6), "controller.lost": lost}
    assert benchmarks.trajectory_error(run, ref)["position_rms_um"] == pytest.approx(5.0, rel=1e-9)


def test_realtime_mean_pump_row_differs_from_the_default_hybrid_only_in_the_pumps_fidelity():
    """The real-time row ``hybrid_mean_pumps`` is the main job's hybrid master on the same device
    with both syringe pumps in mean fidelity, and nothing else changed: its resolved scenario
    equals the ``hybrid`` row's with the two pumps' fidelity put back to pulse."""
    import copy

    from cosim.scenario import read_scenario
    rows = benchmarks.realtime_variants()
    resolved = {name: read_scenario(benchmarks.SCEN / "hold_and_ramp.yaml", rows[name])[1]
                for name in ("hybrid", "hybrid_mean_pumps")}
    pumps = ("pump_main", "pump_cell")
    for pump in pumps:
        assert resolved["hybrid"]["components"][pump]["parameters"]["fidelity"] == "pulse"
        assert resolved["hybrid_mean_pumps"]["components"][pump]["parameters"]["fidelity"] == "mean"
    back = copy.deepcopy(resolved["hybrid_mean_pumps"])
    for pump in pumps:
        back["components"][pump]["parameters"]["fidelity"] = "pulse"
    assert back == resolved["hybrid"]

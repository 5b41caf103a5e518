"""FMU export (fmus/), FMU components in scenarios, SSP export, and safe FMU import.

Agreement tolerance, native against FMU.  An exported FMU runs the very same native class
in the same Python process: inputs and outputs cross the FMI C interface as IEEE doubles
(exact), the state snapshot is the component's own ``get_state()`` pickled (exact for
floats and numpy arrays), and the master is the same with the same steps.  So the
expected difference is zero, bit for bit.  The only legitimate sources of a difference
are order-of-evaluation round-off, e.g. a component whose ``_update_outputs`` is
evaluated a different number of times (``cosim.fmu`` sets the inputs once more before
``fmi2DoStep``) and keeps a cache, or input extrapolation (FMUs built here cannot
interpolate inputs, so a master with ``extrapolation: 1`` hands them held inputs).  A
round-off perturbation of a few ulp per step, carried by stable (dissipative) dynamics,
accumulates at most linearly in the number of steps N: |y_fmu - y_native| <=
N * c * eps * max|y| with c ~ 16 ulp per step.  That is the tolerance used below
(``_tolerance``); every run observed so far agrees exactly.
"""
from __future__ import annotations

import copy
import json
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from cosim.component import Status
from cosim.fmu import FMUError, check_archive, fmu_component, read_description
from cosim.masters import MASTERS
from cosim.scenario import ScenarioError, ScenarioSpec, import_class, read_scenario
from cosim.system import Connection, System
from fmus import export
from fmus.inputs import GENERIC, INPUTS, simulate_alone
from fmus.slave_template import decode_string, encode_string

REPO = Path(__file__).resolve().parents[1]
EPS = np.finfo(float).eps
FAST = ["SyringePump", "Tubing", "ChipNetwork", "TrackerController"]
ALL = [r.split(":")[1] for r in export.all_components()]  # listed + discovered in components/


def _tolerance(n_steps: int, scale: float) -> float:
    return 16 * EPS * max(n_steps, 1) * scale + 1e-300


@pytest.fixture(scope="module")
def build_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("fmus")


_BUILT: dict[str, Path] = {}


def built(ref: str, out: Path) -> Path:
    if ref not in _BUILT:
        _BUILT[ref] = export.build_fmu(ref, out)
    return _BUILT[ref]


# ---- string parameters -----------------------------------------------------------------
@pytest.mark.parametrize("value", ["pulse", "", "A12-17-000A", "5", "true", [{"t": "0 s", "q": "2 uL/min"}],
                                   {"a": [1, 2]}, "0 m^3/s"])
def test_string_parameters_round_trip_as_json(value):
    text = encode_string(value)
    assert isinstance(text, str)
    assert decode_string(text) == value


# ---- the oscillator (issue 2): an FMU built here from a native component -----------------
OSC = {"MassOne": "cosim.examples.oscillator:MassOne", "MassTwo": "cosim.examples.oscillator:MassTwo"}
OSC_LINKS = [Connection("m2.F_c", "m1.F_c"), Connection("m1.x1", "m2.x1"), Connection("m1.v1", "m2.v1")]


def _oscillator(build_dir, fmu: bool, params1=None, params2=None):
    from cosim.examples.oscillator import MassOne, MassTwo
    params1, params2 = params1 or {}, params2 or {}
    if fmu:
        return {"m1": fmu_component("m1", built(OSC["MassOne"], build_dir), params1),
                "m2": fmu_component("m2", built(OSC["MassTwo"], build_dir), params2)}
    return {"m1": MassOne("m1", **params1), "m2": MassTwo("m2", **params2)}


def _run(components, master, step, t_end, **opts):
    system = System(components, OSC_LINKS)
    m = MASTERS[master](system, step, **opts)
    rows = []
    m.run(t_end, on_step=lambda t: rows.append([t, *components["m1"].y, *components["m2"].y]))
    return np.array(rows), m.stats


def _close(components):
    for c in components.values():
        if hasattr(c, "close"):
            c.close()


@pytest.mark.parametrize("master", ["jacobi", "gauss_seidel"])
def test_oscillator_fmu_gives_the_native_answer(build_dir, master):
    params1, params2 = {"d1": 0.1}, {"dc": 0.5, "x2_0": 0.2}
    native, _ = _run(_oscillator(build_dir, False, params1, params2), master, 0.01, 2.0)
    comps = _oscillator(build_dir, True, params1, params2)
    try:
        fmu, _ = _run(comps, master, 0.01, 2.0)
    finally:
        _close(comps)
    assert native.shape == fmu.shape == (201, 5)
    tol = _tolerance(len(native), np.max(np.abs(native)))
    assert np.max(np.abs(fmu - native)) <= tol
    # both ran the oscillator: x1 swings through zero from x1_0 = 1
    assert native[:, 1].min() < -0.5 and native[0, 1] == 1.0


def test_rollback_through_fmu_state(build_dir):
    """The adaptive master rejects steps and rolls back through fmi2Get/SetFMUstate
    (serialised): the FMU run must take the same steps and give the native answer."""
    native_c = _oscillator(build_dir, False)
    native, ns = _run(native_c, "adaptive", 0.05, 0.5, tolerance=1e-3)
    comps = _oscillator(build_dir, True)
    try:
        assert all(c.can_rollback for c in comps.values())
        fmu, fs = _run(comps, "adaptive", 0.05, 0.5, tolerance=1e-3)
    finally:
        _close(comps)
    assert ns.rollbacks > 0 and fs.rollbacks == ns.rollbacks and fs.steps == ns.steps
    assert native.shape == fmu.shape
    assert np.max(np.abs(fmu - native)) <= _tolerance(len(native), np.max(np.abs(native)))


def test_fmu_state_restores_bit_for_bit(build_dir):
    """Snapshot a stateful device FMU, step on, restore, step again: identical outputs,
    also for the state outside the registered variables (pump position, RNG draws)."""
    pump = fmu_component("p", built("components.fluidics.pumps:SyringePump", build_dir),
                         {"mode": "follow", "fidelity": "pulse", "reproducibility": 0.002})
    try:
        t, dt = 0.0, 1e-3
        u = np.array([2e-9])
        for _ in range(50):
            pump.set_input_vector(u)
            assert pump.do_step(t, dt) == Status.OK
            t += dt
        snap, t_snap = pump.get_state(), t
        assert isinstance(snap[0], bytes)  # serialised (canSerializeFMUstate)
        first = []
        for _ in range(50):
            pump.set_input_vector(u)
            pump.do_step(t, dt)
            t += dt
            first.append(pump.y.copy())
        pump.set_state(snap)
        assert pump.t == t_snap
        t = t_snap
        again = []
        for _ in range(50):
            pump.set_input_vector(u)
            pump.do_step(t, dt)
            t += dt
            again.append(pump.y.copy())
        assert np.array_equal(np.array(first), np.array(again))
        assert np.array(first)[:, 1].max() > 0  # the volume moved, so the state mattered
    finally:
        pump.close()


# ---- exported device FMUs: validator, stand-alone run, agreement ----------------------------
def _drive(comp, name, n_steps=None):
    """Step a component (native or FMU) with its documented input; outputs per step."""
    spec = INPUTS.get(name, GENERIC)
    dt, stop = spec["step"], spec["stop"]
    n = n_steps or int(round(stop / dt))
    names = comp.input_names()
    u = np.array([v.start for v in comp.input_variables()], dtype=float)
    signals = spec.get("signals", {})
    rows, t = [comp.y.copy()], 0.0
    for k in range(n):
        t = k * dt
        for key, pts in signals.items():
            u[names.index(key)] = [v for tk, v in pts if tk <= t + 1e-12][-1]
        comp.set_input_vector(u.copy())
        status = comp.do_step(t, dt)
        assert status <= Status.WARNING
        rows.append(comp.y.copy())
    return np.array(rows)


def _check_component(ref, build_dir):
    name = ref.split(":")[1]
    path = built(ref, build_dir)
    assert export.validate(path) == []
    res = simulate_alone(str(path), name)
    assert len(res) >= 2 and all(np.all(np.isfinite(res[k])) for k in res.dtype.names)
    cls = export.load_class(ref)
    params = INPUTS.get(name, GENERIC).get("start_values", {})
    native = _drive(cls(name, **params), name)
    fmu = fmu_component(name, path, params)
    try:
        out = _drive(fmu, name)
    finally:
        fmu.close()
    assert fmu.output_names() == cls.output_names()
    scale = np.max(np.where(np.isnan(native), 0.0, np.abs(native)), axis=0)
    diff = np.abs(out - native)
    same_nan = np.isnan(out) == np.isnan(native)
    assert same_nan.all()
    assert np.all(np.nan_to_num(diff) <= _tolerance(len(native), 1.0) * np.maximum(scale, 1e-300))


@pytest.mark.parametrize("name", FAST)
def test_device_fmu_validates_runs_alone_and_matches_native(name, build_dir):
    _check_component(export.resolve(name), build_dir)


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in ALL if n not in FAST])
def test_device_fmu_validates_runs_alone_and_matches_native_slow(name, build_dir):
    _check_component(export.resolve(name), build_dir)


def test_declarations_are_the_fmu_variables(build_dir):
    """Names, causality, variability, units, start and dependencies come from the class."""
    from components.fluidics.chip import ChipNetwork
    md = read_description(built("components.fluidics.chip:ChipNetwork", build_dir))
    svs = {sv.name: sv for sv in md.modelVariables}
    assert [sv.name for sv in md.modelVariables] == [v.name for v in ChipNetwork.variables]
    for v in ChipNetwork.variables:
        sv = svs[v.name]
        assert sv.causality == v.causality.value and sv.variability == v.variability.value
        assert (sv.unit or "") == (v.unit if v.unit not in ("1", "-") else "")
        assert sv.description == (v.description or None)
        if v.type == "real" and sv.start is not None:
            s = float(sv.start)
            assert (np.isnan(s) and np.isnan(v.start)) or s == v.start
    deps = {u.variable.name: u.dependencies for u in md.outputs}
    for out, inputs in ChipNetwork.feedthrough().items():
        assert [d.name for d in deps[out]] == list(inputs)
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate


def test_device_list_is_complete():
    assert set(export.DEVICE_COMPONENTS) <= set(export.discover())


def test_cli_export(tmp_path):
    from cosim.cli import main
    assert main(["export", "Tubing", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "Tubing.fmu").is_file()
    assert main(["export", "NoSuchThing", "--out", str(tmp_path)]) == 2
    assert main(["export", "--ssp", str(REPO / "scenarios/flow_split.yaml"), "--out", str(tmp_path)]) == 0
    assert zipfile.is_zipfile(tmp_path / "flow_split.ssp")


# ---- scenarios with every component from an FMU --------------------------------------------
def _fmu_scenario(raw: dict, build_dir: Path) -> dict:
    """The same scenario with each component taken from its class's exported FMU."""
    raw = copy.deepcopy(raw)
    for name, c in raw["components"].items():
        cls = import_class(c["type"], name)
        c["fmu"] = str(built(c.pop("type"), build_dir))
        c["source"] = "fmu"
        # the native loader gives a component without a seed the scenario's seed
        if "seed" in {v.name for v in cls.variables} and "seed" not in c.get("parameters", {}):
            c.setdefault("parameters", {})["seed"] = raw.get("seed", 0)
    return raw


# native and FMU components under the same fixed-step co-simulation (the scenario's own master,
# hybrid since issue 14, integrates the native chip and valves as one ODE, the FMUs not)
GS_1MS = "master={type: gauss_seidel, step: 1 ms}"


def _compare_scenario(path, build_dir, overrides=(), monkeypatch=None):
    from cosim.run import run_scenario
    spec, raw = read_scenario(REPO / path, list(overrides))
    native = run_scenario(spec, raw, None, progress=False)
    if not native.complete and monkeypatch is not None and "is not finite" in (native.error or ""):
        # an output that is NaN by design (transport.time_of_flight before arrival) trips the
        # System's finiteness check; the comparison native/FMU does not need it: off for both
        monkeypatch.setattr(System, "check_finite", lambda self, t, outputs=None: None)
        native = run_scenario(spec, raw, None, progress=False)
    if not native.complete:
        pytest.skip(f"native {spec.name} does not run now: {native.error}")
    raw_f = _fmu_scenario(raw, build_dir)
    spec_f = ScenarioSpec.model_validate(raw_f)
    spec_f._base_dir = REPO / "scenarios"
    fmu = run_scenario(spec_f, raw_f, None, progress=False)
    assert fmu.complete, fmu.error
    n = len(native.arrays["time"])
    assert set(fmu.arrays) == set(native.arrays)
    for key, a in native.arrays.items():
        b = fmu.arrays[key]
        assert a.shape == b.shape, key
        assert np.all(np.isnan(a) == np.isnan(b)), key
        tol = _tolerance(n, float(np.nanmax(np.abs(a))) if a.size else 0.0)
        assert np.nanmax(np.abs(a - b)) <= tol, key
    for key, value in native.summary.items():
        if key == "wall_time_s":
            continue
        other = fmu.summary[key]
        if isinstance(value, float):
            assert other == pytest.approx(value, rel=16 * EPS * n, abs=1e-300, nan_ok=True), key
        else:
            assert other == value, key
    return native, fmu


def test_flow_split_from_fmus_matches_native(build_dir):
    _compare_scenario("scenarios/flow_split.yaml", build_dir, ["duration=1 s"])


@pytest.mark.slow
def test_flow_split_full_from_fmus_matches_native(build_dir):
    _compare_scenario("scenarios/flow_split.yaml", build_dir)


@pytest.mark.slow
def test_hold_and_ramp_from_fmus_matches_native(build_dir, monkeypatch):
    _compare_scenario("scenarios/hold_and_ramp.yaml", build_dir, [GS_1MS], monkeypatch=monkeypatch)


def test_hold_and_ramp_start_from_fmus_matches_native(build_dir, monkeypatch):
    """The whole device (nine components, feedback through camera and controller), 0.3 s."""
    _compare_scenario("scenarios/hold_and_ramp.yaml", build_dir, ["duration=0.3 s", GS_1MS], monkeypatch)


def test_fmu_scenario_error_is_one_line(tmp_path):
    bad = tmp_path / "bad.fmu"
    bad.write_bytes(b"not a zip")
    raw = {"name": "x", "duration": "1 s", "master": {"step": "1 ms"},
           "components": {"a": {"source": "fmu", "fmu": str(bad)}}}
    from cosim.scenario import build_system
    spec = ScenarioSpec.model_validate(raw)
    with pytest.raises(ScenarioError, match="not a zip archive"):
        build_system(spec)


# ---- SSP ------------------------------------------------------------------------------------
# short, and the main pump in mean fidelity so that flow reaches the chip within the run
SSP_OVERRIDES = ["duration=0.3 s", "components.pump_main.parameters.fidelity=mean"]
NS = {"ssd": export.SSD_NS, "ssc": export.SSC_NS, "ssv": export.SSV_NS}


@pytest.fixture(scope="module")
def flow_split_ssp(tmp_path_factory):
    out = tmp_path_factory.mktemp("ssp")
    return export.export_ssp(REPO / "scenarios/flow_split.yaml", out, SSP_OVERRIDES)


def test_ssp_structure_parses_back(flow_split_ssp):
    from fmpy.ssp.ssd import read_ssd
    spec, _ = read_scenario(REPO / "scenarios/flow_split.yaml")
    with zipfile.ZipFile(flow_split_ssp) as z:
        names = set(z.namelist())
        root = ET.fromstring(z.read("SystemStructure.ssd"))
        ssv = ET.fromstring(z.read("resources/parameters.ssv"))
    assert {"SystemStructure.ssd", "resources/parameters.ssv"} <= names
    assert {f"resources/{c}.fmu" for c in spec.components} <= names
    elements = root.findall("ssd:System/ssd:Elements/ssd:Component", NS)
    assert [e.get("name") for e in elements] == list(spec.components)
    conns = [(c.get("startElement") + "." + c.get("startConnector"), c.get("endElement") + "." + c.get("endConnector"))
             for c in root.findall("ssd:System/ssd:Connections/ssd:Connection", NS)]
    assert conns == [tuple(c) for c in spec.connections]
    chip = next(e for e in elements if e.get("name") == "chip")
    kinds = {c.get("name"): c.get("kind") for c in chip.findall("ssd:Connectors/ssd:Connector", NS)}
    assert kinds["q_main"] == "input" and kinds["strain_rate"] == "output"
    params = {p.get("name"): p[0] for p in ssv.findall("ssv:Parameters/ssv:Parameter", NS)}
    assert float(params["chip.width"].get("value")) == pytest.approx(500e-6)
    assert params["chip.width"].get("unit") == "m"
    assert json.loads(params["pump_main.profile"].get("value"))[1]["q"] == "30 uL/min"
    assert params["pump_main.seed"].get("value") == "0"   # the scenario seed, as the loader does
    ssd = read_ssd(str(flow_split_ssp))                      # fmpy's reader validates against the XSD
    assert len(ssd.system.elements) == 3


def test_ssp_runs_in_fmpy_like_the_jacobi_master(flow_split_ssp):
    """fmpy's SSP master is fixed-step Jacobi (all components step on the outputs of the
    previous communication point): it must reproduce the scenario under our Jacobi master."""
    from cosim.run import run_scenario
    res = export.run_ssp(flow_split_ssp, step_size=1e-3)
    spec, raw = read_scenario(REPO / "scenarios/flow_split.yaml",
                              SSP_OVERRIDES + ["master.type=jacobi"])
    native = run_scenario(spec, raw, None, progress=False)
    # fmpy's row at t_k holds the outputs after the step from t_k, i.e. at t_k + h
    for key in ("chip.p_inlet", "chip.strain_rate", "pump_main.q", "chip.volume_out"):
        a = native.arrays[key][1:]
        b = res[key][: len(a)]
        assert len(a) == len(b) == 300
        assert np.max(np.abs(a - b)) <= _tolerance(len(a), np.max(np.abs(a))), key
    assert np.max(res["chip.p_inlet"]) > 0


# ---- safe import: malformed archives -------------------------------------------------------
MD = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="{version}" modelName="m" guid="{{1}}" {extra}>
  {iface}
  <ModelVariables/>
  <ModelStructure/>
</fmiModelDescription>"""


def _zip(path: Path, members: dict[str, bytes | str]) -> Path:
    with zipfile.ZipFile(path, "w") as z:
        for name, data in members.items():
            z.writestr(zipfile.ZipInfo(name), data)
    return path


def _md(version="2.0", iface='<CoSimulation modelIdentifier="m"/>', extra=""):
    return MD.format(version=version, iface=iface, extra=extra)


@pytest.mark.parametrize("members, message", [
    ({"/etc/evil": "x", "modelDescription.xml": _md()}, "unsafe member path '/etc/evil'"),
    ({"../evil.txt": "x", "modelDescription.xml": _md()}, "unsafe member path '../evil.txt'"),
    ({"resources/../../evil.txt": "x", "modelDescription.xml": _md()}, "unsafe member path"),
    ({"C:/evil.txt": "x", "modelDescription.xml": _md()}, "unsafe member path"),
    ({"..\\evil.txt": "x", "modelDescription.xml": _md()}, "unsafe member path"),
    ({"resources/readme.txt": "x"}, "modelDescription.xml is missing"),
    ({"modelDescription.xml": "<fmiModelDescription fmiVersion='2.0'"}, "malformed modelDescription.xml"),
    ({"modelDescription.xml": "not xml at all"}, "malformed modelDescription.xml"),
    ({"modelDescription.xml": _md(version="1.0", iface="", extra='modelIdentifier="m" numberOfContinuousStates="0" numberOfEventIndicators="0"')},
     "FMI version 1.0, expected 2.0"),
    ({"modelDescription.xml": _md(iface='<ModelExchange modelIdentifier="m"/>')},
     "no co-simulation interface (model exchange only)"),
])
def test_malformed_fmus_are_refused(tmp_path, members, message):
    path = _zip(tmp_path / "bad.fmu", members)
    with pytest.raises(FMUError) as err:
        fmu_component("x", path)
    assert message in str(err.value)
    assert str(err.value).startswith("bad.fmu")
    assert "\n" not in str(err.value)


def test_not_a_zip_and_missing_file_are_refused(tmp_path):
    (tmp_path / "text.fmu").write_text("hello")
    with pytest.raises(FMUError, match="is not a zip archive"):
        check_archive(tmp_path / "text.fmu")
    with pytest.raises(FMUError, match="no FMU file"):
        check_archive(tmp_path / "absent.fmu")


def test_refusal_happens_before_extraction(tmp_path, monkeypatch):
    """Nothing of an unsafe archive is written anywhere."""
    monkeypatch.setenv("TMPDIR", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    path = _zip(tmp_path / "bad.fmu", {"../escaped.txt": "x", "modelDescription.xml": _md()})
    with pytest.raises(FMUError):
        fmu_component("x", path)
    assert not (tmp_path / "escaped.txt").exists()
    assert list((tmp_path / "tmp").iterdir()) == []

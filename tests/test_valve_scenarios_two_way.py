"""Every scenario with a valve runs the two-way valve-fluid model (issue 15, "Done when"):
each valve's swept flow enters the chip and the chip's chamber pressure loads the valve (a
pressure-regulator "valve" has no pressure input: its Norton flow carries the coupling).  A
study file (``base:``) is checked through the scenario it runs; its ``set:`` changes values,
not wiring."""
from pathlib import Path

import pytest

from cosim.assembly import expand
from cosim.scenario import import_class, read_yaml_mapping

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted(p for p in (ROOT / "scenarios").rglob("*.yaml") if "tuned" not in p.parts)


def _valves(raw: dict):
    """(name, swept-flow outputs, its pressure inputs) of every component that sweeps fluid."""
    for name, spec in (raw.get("components") or {}).items():
        if not spec or "type" not in spec or spec["type"].endswith(".fmu"):
            continue
        cls = import_class(spec["type"], f"components.{name}.type")
        swept = [v.name for v in cls.variables if v.name.startswith("q_displaced") and v.causality == "output"]
        pins = {v.name for v in cls.variables if v.name.startswith("p_gauge") and v.causality == "input"}
        if swept:
            yield name, swept, pins


def _scenarios_with_valves():
    out = []
    for path in SCENARIOS:
        raw = read_yaml_mapping(path)
        if "base" in raw:
            raw = read_yaml_mapping(path.parent / raw["base"])
        if "components" not in raw and "assembly" not in raw:
            continue                                   # a study or tuning file, not a scenario
        raw = expand(raw)
        valves = list(_valves(raw))
        if valves:
            out.append((path.relative_to(ROOT).as_posix(), raw, valves))
    return out


CASES = _scenarios_with_valves()


def test_the_valve_scenarios_are_found():
    names = {c[0] for c in CASES}
    assert {"scenarios/hold_and_ramp.yaml", "scenarios/hold_and_ramp_dual.yaml",
            "scenarios/hold_and_ramp_pneumatic.yaml", "scenarios/design_space_stiff.yaml"} <= names


@pytest.mark.parametrize("path,raw,valves", CASES, ids=[c[0] for c in CASES])
def test_every_valve_pushes_fluid_into_the_chip_and_feels_its_chamber(path, raw, valves):
    wires = {(s, t) for s, t in raw.get("connections") or []}
    for name, swept, pins in valves:
        for q in swept:
            side = q.rsplit("_", 1)[1] if q != "q_displaced" else name.rsplit("_", 1)[1]
            assert (f"{name}.{q}", f"chip.q_displaced_{side}") in wires, f"{path}: {name}.{q} not into the chip"
            pin = "p_gauge" + ("" if q == "q_displaced" else f"_{side}")
            if pins:
                assert pin in pins and (f"chip.p_chamber_{side}", f"{name}.{pin}") in wires, \
                    f"{path}: {name}.{pin} not from chip.p_chamber_{side}"

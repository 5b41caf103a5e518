"""Scenario files: YAML read with a safe loader, validated by a pydantic schema.

Quantities carry units (``100 um``, ``2 uL/min``, ``0.01 Pa*s``) and are converted to SI
here, at the edge; component parameters are checked against the component's own
declarations (unit dimension, min/max).  Every problem is reported as one
:class:`ScenarioError` naming the key path and the offending value.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from . import safe_yaml
from .component import Component, ParameterError
from .assembly import expand
from .errors import ScenarioError
from .parameters import resolve
from .overrides import OverrideError
from .overrides import apply_overrides as _apply_overrides
from .registry import ImportRefused, import_object
from .run_folder import check_run_name
from .system import Connection, System, WiringError, upstream
from .time_checks import TimeError, check_times
from .units import UnitError, parse_quantity

REDUCTIONS = ("final", "max", "min", "mean", "rms", "initial")


def _seconds(value):
    try:
        return parse_quantity(value, "s")
    except UnitError as exc:
        raise ValueError(str(exc)) from None


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class MasterSpec(_Strict):
    type: Literal["jacobi", "gauss_seidel", "multirate", "adaptive", "monolithic", "hybrid"] = "gauss_seidel"
    step: float = Field(gt=0, description="communication step [s]")
    extrapolation: Literal[0, 1] = 0
    tolerance: float | None = Field(None, gt=0)
    atol: float | None = Field(None, gt=0)
    min_step: float | None = Field(None, gt=0)
    max_step: float | None = Field(None, gt=0)
    base: Literal["jacobi", "gauss_seidel"] | None = None
    control: Literal["local", "global"] | None = None
    rates: dict[str, int] | None = None
    method: Literal["Radau", "BDF", "LSODA", "Rodas", "CVODES"] | None = None
    rtol: float | None = Field(None, gt=0)
    loop_solver: Literal["fixed_point", "newton"] | None = None
    compiled: bool | None = None
    jit: bool | None = None
    compiled_step: bool | None = None
    block_events: bool | None = None      # hybrid: the block's own events in the compiled loop (compiled_events)
    sample_reads: bool | None = None      # hybrid: sample instants that only read inputs, from the interpolant
    co_simulate: list[str] | None = None
    event_grid: int | None = Field(None, ge=1, le=1000)

    @field_validator("step", "min_step", "max_step", mode="before")
    @classmethod
    def _time(cls, v):
        return None if v is None else _seconds(v)

    def master_options(self) -> dict:
        return {k: getattr(self, k) for k in ("tolerance", "atol", "min_step", "max_step", "base", "control",
                                              "rates", "method", "rtol", "compiled", "jit", "compiled_step", "block_events", "sample_reads",
                                              "co_simulate", "event_grid") if getattr(self, k) is not None}


class ComponentSpec(_Strict):
    type: str | None = None
    source: Literal["native", "fmu"] = "native"
    fmu: str | None = None
    parameters: dict[str, Any] = {}


class SummaryItem(_Strict):
    of: str
    reduce: Literal["final", "max", "min", "mean", "rms", "initial"] = "final"


class ScenarioSpec(_Strict):
    name: str
    description: str = ""
    assembly: str | None = None
    parameters: dict[str, Any] = {}
    setup: list[str] = []
    derived: dict[str, Any] = {}
    duration: float = Field(gt=0)
    seed: int = 0
    master: MasterSpec
    components: dict[str, ComponentSpec]
    connections: list[tuple[str, str]] = []
    outputs: list[str] | None = None
    record_every: int = Field(1, ge=1)
    summary: dict[str, Any] = {}
    report: str | None = None

    @field_validator("name")
    @classmethod
    def _name(cls, v):
        return check_run_name(v)

    @field_validator("duration", mode="before")
    @classmethod
    def _duration(cls, v):
        return _seconds(v)


def validation_error(exc: ValidationError) -> ScenarioError:
    """The first pydantic error as a one-line ScenarioError naming its key path."""
    err = exc.errors()[0]
    path = ".".join(str(p) for p in err["loc"])
    value = err.get("input")
    msg = err["msg"].removeprefix("Value error, ")
    if err["type"] == "extra_forbidden":
        msg = "unknown key"
    elif err["type"] == "missing":
        value, msg = None, "required key is missing"
    if isinstance(value, (dict, list)):
        value = None
    return ScenarioError(path, value, msg)


def apply_overrides(raw: dict, overrides: list[str]) -> dict:
    """Apply ``key.path=value`` overrides (:mod:`cosim.overrides`) to the raw scenario."""
    try:
        return _apply_overrides(raw, overrides)
    except OverrideError as exc:
        raise ScenarioError(exc.path, exc.value, exc.message) from None


def read_yaml_mapping(path: Path, what: str = "scenario", error: type[ScenarioError] = ScenarioError) -> dict:
    """A YAML file (bounded safe loader, :mod:`cosim.safe_yaml`) holding a mapping; one-line ``error`` otherwise."""
    if not path.is_file():
        raise error(what, str(path), "file not found")
    try:
        raw = safe_yaml.read(path)
    except safe_yaml.YAMLInputError as exc:
        raise error(what, str(path), str(exc)) from None
    if not isinstance(raw, dict):
        raise error(what, str(path), "must be a mapping")
    return raw


def run_setup(raw: dict) -> dict:
    """Apply the ``setup`` hooks in order: each ``f(scenario: dict) -> dict`` gets the resolved
    scenario and returns it with what it computed filled in (or raises ScenarioError)."""
    for i, ref in enumerate(raw.get("setup") or []):
        raw = _import(ref, f"setup.{i}")(raw)
    return raw


def resolve_scenario(raw: dict, overrides: list[str] = ()) -> dict:
    """Assembly expanded, ``--set`` overrides applied, ``${name}`` references replaced, setup
    hooks run: the fully resolved scenario (what a results file stores)."""
    return run_setup(resolve(apply_overrides(expand(raw), list(overrides))))


def read_scenario(path: str | Path, overrides: list[str] = ()) -> tuple[ScenarioSpec, dict]:
    """Read, resolve and validate a scenario file; return the spec and the resolved dict."""
    path = Path(path)
    raw = resolve_scenario(read_yaml_mapping(path), overrides)
    try:
        spec = ScenarioSpec.model_validate(raw)
    except ValidationError as exc:
        raise validation_error(exc) from None
    try:
        check_times(spec.duration, spec.master)
    except TimeError as exc:
        raise ScenarioError(exc.path, _raw_at(raw, exc.path, exc.value), exc.message) from None
    spec._base_dir = path.parent  # type: ignore[attr-defined]
    return spec, raw


def _raw_at(raw: dict, path: str, default):
    """The value as the user wrote it at ``path`` (``master.step``), else ``default``."""
    node = raw
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            return default
        node = node[part]
    return node


def _import(ref: str, path: str):
    """``module:attribute`` from an allowed package (:mod:`cosim.registry`), or a ScenarioError."""
    try:
        return import_object(ref)
    except ImportRefused as exc:
        raise ScenarioError(path, ref, str(exc)) from None


def import_class(ref: str, path: str) -> type[Component]:
    """``module:Class`` -> the class, or a ScenarioError naming ``path``."""
    cls = _import(ref, path)
    if not (isinstance(cls, type) and issubclass(cls, Component)):
        raise ScenarioError(path, ref, "is not a cosim Component")
    return cls


def parse_parameters(cls: type[Component], params: dict, path: str) -> dict:
    """Convert quantities to SI using the class's declared units."""
    declared = {v.name: v for v in cls.variables if v.causality.value == "parameter"}
    out = {}
    for key, value in params.items():
        where = f"{path}.{key}"
        if key not in declared:
            raise ScenarioError(where, value, f"unknown parameter of {cls.__name__} "
                                f"(known: {', '.join(sorted(declared))})")
        var = declared[key]
        if var.type == "real":
            try:
                value = parse_quantity(value, var.unit)
            except UnitError as exc:
                raise ScenarioError(where, value, str(exc)) from None
        elif var.type == "integer":
            if not isinstance(value, int) or isinstance(value, bool):
                raise ScenarioError(where, value, "must be an integer")
        elif var.type == "boolean":
            if not isinstance(value, bool):
                raise ScenarioError(where, value, "must be true or false")
        out[key] = value
    return out


def given_parameters(raw: dict, name: str) -> tuple[type[Component], dict]:
    """A native component of a resolved scenario: its class and the parameters the scenario
    gives, in SI and inside their declared bounds (reported as written); for setup hooks."""
    cspec = (raw.get("components") or {}).get(name)
    if not isinstance(cspec, dict) or not cspec.get("type"):
        raise ScenarioError(f"components.{name}", None, "a native component with a type is needed here")
    cls = import_class(cspec["type"], f"components.{name}.type")
    written = cspec.get("parameters") or {}
    given = parse_parameters(cls, written, f"components.{name}.parameters")
    for var in cls.variables:                  # a hook must not compute with an impossible value
        why = var.bound_violation(given[var.name]) if var.name in given and var.type in ("real", "integer") else None
        if why:
            raise ScenarioError(f"components.{name}.parameters.{var.name}", written[var.name], why)
    return cls, given


def si_parameters(raw: dict, name: str) -> tuple[type[Component], dict]:
    """:func:`given_parameters` completed with the declared defaults."""
    cls, given = given_parameters(raw, name)
    defaults = {v.name: v.start for v in cls.variables if v.causality.value == "parameter"}
    return cls, {**defaults, **given}


def _check_ref(ref: str, where: str, components: dict) -> tuple[str, str]:
    if not isinstance(ref, str) or "." not in ref:
        raise ScenarioError(where, ref, "must be 'component.variable'")
    comp, var = ref.split(".", 1)
    if comp not in components:
        raise ScenarioError(where, ref, f"no component '{comp}'")
    return comp, var


def requested_components(spec: ScenarioSpec) -> set[str] | None:
    """Components named by the requested outputs and summary; None when all are wanted."""
    if spec.outputs is None:
        return None
    refs = list(spec.outputs) + [item["of"] for key, item in spec.summary.items()
                                 if key != "hook" and isinstance(item, dict) and "of" in item]
    return {_check_ref(r, "outputs", spec.components)[0] for r in refs}


def build_system(spec: ScenarioSpec) -> tuple[System, list[str], list[str]]:
    """Instantiate what the requested outputs need; return (system, recorded refs, pruned)."""
    connections = []
    for i, (src, dst) in enumerate(spec.connections):
        _check_ref(src, f"connections.{i}", spec.components)
        _check_ref(dst, f"connections.{i}", spec.components)
        connections.append(Connection(src, dst))
    roots = requested_components(spec)
    keep = set(spec.components) if roots is None else upstream(connections, roots)
    pruned = [n for n in spec.components if n not in keep]
    components = {}
    for name, cspec in spec.components.items():
        if name not in keep:
            continue
        components[name] = instantiate(name, cspec, spec)
    connections = [c for c in connections if c.target_component in keep]
    try:
        system = System(components, connections, loop_solver=spec.master.loop_solver)
    except (WiringError, RuntimeError) as exc:
        raise ScenarioError("connections", None, str(exc)) from None
    if spec.outputs is None:
        refs = [f"{n}.{o}" for n, c in components.items() for o in c.output_names()]
    else:
        refs = []
        for i, ref in enumerate(spec.outputs):
            comp, var = _check_ref(ref, f"outputs.{i}", spec.components)
            names = components[comp].output_names()
            if var == "*":
                refs += [f"{comp}.{o}" for o in names]
            elif var not in names:
                raise ScenarioError(f"outputs.{i}", ref, f"{type(components[comp]).__name__} has no output '{var}'")
            else:
                refs.append(ref)
    return system, refs, pruned


def instantiate(name: str, cspec: ComponentSpec, spec: ScenarioSpec) -> Component:
    path = f"components.{name}"
    if cspec.source == "fmu":
        from .fmu import FMUError, fmu_component
        from .fmu import read_description as read_fmu_description
        if not cspec.fmu:
            raise ScenarioError(f"{path}.fmu", None, "source: fmu needs the path of the .fmu file")
        fmu_path = Path(cspec.fmu)
        if not fmu_path.is_absolute():
            fmu_path = Path(getattr(spec, "_base_dir", ".")) / fmu_path
            if not fmu_path.exists():
                fmu_path = Path(cspec.fmu)
        params = dict(cspec.parameters)
        try:
            if "seed" not in params and any(v.name == "seed" for v in read_fmu_description(fmu_path).modelVariables):
                params["seed"] = spec.seed
            return fmu_component(name, str(fmu_path), params)
        except FMUError as exc:
            raise ScenarioError(f"{path}.fmu", cspec.fmu, str(exc)) from None
    if not cspec.type:
        raise ScenarioError(f"{path}.type", None, "required key is missing")
    cls = import_class(cspec.type, f"{path}.type")
    params = parse_parameters(cls, cspec.parameters, f"{path}.parameters")
    if "seed" in {v.name for v in cls.variables} and "seed" not in params:
        params["seed"] = spec.seed
    try:
        return cls(name, **params)
    except ParameterError as exc:
        raise ScenarioError(f"{path}.parameters.{exc.key}", cspec.parameters.get(exc.key, exc.value),
                            exc.message) from None

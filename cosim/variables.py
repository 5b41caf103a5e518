"""Variable declarations: one per variable, mapping one to one onto FMI 2.0 ScalarVariables."""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


class Causality(str, Enum):
    PARAMETER = "parameter"
    INPUT = "input"
    OUTPUT = "output"
    LOCAL = "local"


class Variability(str, Enum):
    CONSTANT = "constant"
    FIXED = "fixed"
    TUNABLE = "tunable"
    DISCRETE = "discrete"
    CONTINUOUS = "continuous"


@dataclass(frozen=True)
class Variable:
    """A declared variable of a component.

    ``unit`` is an SI unit string understood by :mod:`cosim.units`; values inside the code
    are always in it.  ``type`` is ``"real"``, ``"integer"``, ``"boolean"`` or ``"string"``
    (strings carry structured parameters such as a flow profile, as JSON in an FMU).
    ``depends_on`` lists, for an output, the inputs it depends on directly (FMI
    ModelStructure); ``None`` means all inputs, ``()`` means none (state only).  ``nominal``
    (FMI ``nominal``, optional) is the variable's typical magnitude in SI: the scale of a
    finite-difference step where the value itself is 0, and of an error-controlling master's
    absolute tolerance (atol = rtol x nominal) on outputs that start from 0 at rest.
    ``mean_over_step`` marks an output whose ``do_step`` value is its mean over the last step
    (a pump's delivered flow, a valve's swept flow): not a point value, so a master controls
    its integral over the step, not the value (cosim/masters/adaptive.py).
    """

    name: str
    causality: Causality
    unit: str = ""
    start: object = 0.0
    description: str = ""
    min: float | None = None
    max: float | None = None
    variability: Variability | None = None
    type: str = "real"
    depends_on: tuple[str, ...] | None = ()
    nominal: float | None = None
    mean_over_step: bool = False

    def bound_violation(self, value: float) -> str | None:
        """Why ``value`` (SI) lies outside the declared physical bounds, or None."""
        if self.min is not None and value < self.min:
            return f"must be >= {self.min:g} {self.unit}".rstrip()
        if self.max is not None and value > self.max:
            return f"must be <= {self.max:g} {self.unit}".rstrip()
        return None

    def __post_init__(self):
        if self.variability is None:
            default = {Causality.PARAMETER: Variability.FIXED}.get(
                self.causality, Variability.CONTINUOUS if self.type == "real" else Variability.DISCRETE)
            object.__setattr__(self, "variability", default)


def parameter(name, unit="", start=0.0, description="", min=None, max=None, type="real",
              tunable=False) -> Variable:
    return Variable(name, Causality.PARAMETER, unit, start, description, min, max,
                    Variability.TUNABLE if tunable else Variability.FIXED, type)


def input(name, unit="", start=0.0, description="", min=None, max=None, type="real",  # noqa: A001
          nominal=None) -> Variable:
    return Variable(name, Causality.INPUT, unit, start, description, min, max, None, type, nominal=nominal)


def output(name, unit="", start=0.0, description="", depends_on=(), type="real",
           min=None, max=None, nominal=None, mean_over_step=False) -> Variable:
    return Variable(name, Causality.OUTPUT, unit, start, description, min, max, None, type,
                    tuple(depends_on) if depends_on is not None else None, nominal, mean_over_step)

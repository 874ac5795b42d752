"""Typed errors of nfdi: every message names the offending file, joint, link or parameter.

The errors in parentheses carry their data as attributes and build their own message, so
that a caller can react to ``err.name`` / ``err.available`` rather than parse text.

The hierarchy::

    NfdiError
    ├── UrdfError                a URDF that cannot be read or is physically invalid
    │   └── NotSerialChainError  floating/planar root, branching tree
    ├── RobotNotFoundError       an example-robot-data name that does not exist
    ├── MissingLimitError        a limit the state box needs is not given in the URDF
    ├── ConfigError              a bad parameter (gains, box, scenario, ...)
    │   ├── ShapeError           an array of the wrong shape
    │   │   └── WrongShapeError      (name, expected, got)
    │   ├── UnknownNameError     (name, available): a name that is not among those available
    │   │   ├── UnknownJointError
    │   │   ├── UnknownLinkError
    │   │   └── UnknownFrameError
    │   ├── InvalidChoiceError   (parameter, value, choices)
    │   └── PreflightError       a set-up that cannot work (pre-flight check, strict=True)
    ├── ExtractionError          the sector-nonlinearity extraction failed
    ├── ModelMismatchError       a saved model/result used with another robot or δ
    ├── NonFiniteStateError      a NaN/inf state given to a controller (its state untouched)
    ├── SerializationError       a model/result that cannot be saved or loaded
    ├── OutputError              an output folder that cannot be used (a file, read-only,
    │                            another study writing to it)
    └── DivergenceError          a closed loop diverged (carries the partial result)

Warnings nfdi issues on purpose derive from :class:`NfdiWarning` (a ``UserWarning``), one
line each, naming what is wrong (a joint, a number, a limit); the ``nfdi`` command prints
each as one line ``nfdi <command>: warning: …`` without a source line::

    NfdiWarning
    ├── StateBoxWarning          a state outside the sector model's box (the DNF controller;
    │                            also a RuntimeWarning)
    ├── DivergenceWarning        a run that diverged, returned (ArmSetup.simulate)
    └── PreflightWarning         a set-up that cannot work as given (the pre-flight check)
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "ConfigError",
    "DivergenceError",
    "DivergenceWarning",
    "ExtractionError",
    "InvalidChoiceError",
    "MissingLimitError",
    "ModelMismatchError",
    "NfdiError",
    "NfdiWarning",
    "NonFiniteStateError",
    "NotSerialChainError",
    "OutputError",
    "PreflightError",
    "PreflightWarning",
    "RobotNotFoundError",
    "SerializationError",
    "ShapeError",
    "StateBoxWarning",
    "UnknownFrameError",
    "UnknownJointError",
    "UnknownLinkError",
    "UnknownNameError",
    "UrdfError",
    "WrongShapeError",
]


class NfdiError(Exception):
    """Base class of every error nfdi raises on purpose."""


class UrdfError(NfdiError, ValueError):
    """A URDF that cannot be read, or that describes a physically impossible arm."""


class NotSerialChainError(UrdfError):
    """The URDF is not a fixed-base serial chain (floating/planar root, branches)."""


class RobotNotFoundError(NfdiError, KeyError):
    """A robot name that nfdi or example-robot-data does not have.

    Attributes:
        name: the name asked for (None when raised with a message only).
        available: the valid names (empty when not listed).
        suggestions: the valid names closest to ``name`` ("did you mean"), best first.
    """

    def __init__(self, message_or_name: str, available: Any = None, *,
                 where: str = "example-robot-data has", suggestions: Any = (),
                 what: str = "valid names are", hint: str = ""):
        self.name = message_or_name if available is not None else None
        self.available = tuple(available) if available is not None else ()
        self.suggestions = tuple(suggestions)
        if available is not None:
            guess = (f" (did you mean {' or '.join(self.suggestions)}?)" if self.suggestions
                     else "")
            message_or_name = (f"{where} no robot '{message_or_name}'{guess}; {what}: "
                               f"{_listing(self.available)}{hint}")
        super().__init__(message_or_name)

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class MissingLimitError(NfdiError, ValueError):
    """A joint limit needed (e.g. for a state box) is not given in the URDF."""


class ConfigError(NfdiError, ValueError):
    """A parameter value that is out of range or inconsistent."""


class ShapeError(ConfigError):
    """An array argument of the wrong shape."""


class WrongShapeError(ShapeError):
    """``name`` has shape ``got``; ``expected`` is the shape it must have.

    Attributes:
        name: the argument, e.g. ``"q"``.
        expected: the required shape, e.g. ``(2,)``, or a text such as ``"(N, 4)"``.
        got: the shape given.
        owner: what the argument belongs to (e.g. ``"robot 'ur5'"``), or None.
    """

    def __init__(self, name: str, expected: Any, got: Any, *, owner: str | None = None):
        self.name, self.expected, self.got, self.owner = name, expected, tuple(got), owner
        where = f" for {owner}" if owner else ""
        super().__init__(f"{name} must have shape {expected}{where}, got {self.got}")


def _listing(values: Any) -> str:
    return ", ".join(str(v) for v in values)


class UnknownNameError(ConfigError):
    """``name`` is not one of ``available`` (of ``owner``).

    Attributes:
        name: the name asked for.
        available: the names there are.
        owner: what holds the names (e.g. ``"robot 'two_link'"``), or None.
    """

    #: what the names are (subclasses: ``"joint"``, ``"link"``, ``"frame"``).
    what = "name"

    def __init__(self, name: str, available: Any, *, owner: str | None = None,
                 hint: str = ""):
        self.name, self.available, self.owner = name, tuple(available), owner
        who = f"{owner} has" if owner else "there is"
        super().__init__(f"{who} no {self.what} '{name}'; {self.what}s are: "
                         f"{_listing(self.available)}{hint}")


class UnknownJointError(UnknownNameError):
    """A joint name the robot does not have."""

    what = "joint"


class UnknownLinkError(UnknownNameError):
    """A link name the robot does not have."""

    what = "link"


class UnknownFrameError(UnknownNameError):
    """A frame name the robot's Pinocchio model does not have."""

    what = "frame"


class InvalidChoiceError(ConfigError):
    """``parameter`` is ``value``, which is not one of ``choices``.

    Attributes:
        parameter: the parameter's name, e.g. ``"variant"``.
        value: the value given.
        choices: the values it may take.
    """

    def __init__(self, parameter: str, value: Any, choices: Any):
        self.parameter, self.value, self.choices = parameter, value, tuple(choices)
        super().__init__(f"{parameter} must be one of {_listing(self.choices)}; got {value!r}")


class PreflightError(ConfigError):
    """A set-up that cannot work: the pre-flight check's findings, raised with strict=True.

    Attributes:
        findings: the findings (:class:`nfdi.study.preflight.Finding`), one per problem.
    """

    def __init__(self, message: str, findings: Any = ()):
        super().__init__(message)
        self.findings = tuple(findings)


class NfdiWarning(UserWarning):
    """Base class of every warning nfdi issues on purpose (one line, naming the problem)."""


class StateBoxWarning(NfdiWarning, RuntimeWarning):
    """The first state of a run outside the sector model's box (the DNF controller).

    Attributes:
        step: the controller step k.
        joint: the joint's name (or index).
        quantity: ``"position"`` or ``"velocity"``.
        value: the state entry.
        bounds: (lower, upper) of the box on that entry.
    """

    def __init__(self, message: str, *, step: int = -1, joint: Any = None,
                 quantity: str = "", value: float = float("nan"),
                 bounds: tuple[float, float] = (float("nan"), float("nan"))):
        super().__init__(message)
        self.step, self.joint, self.quantity = step, joint, quantity
        self.value, self.bounds = value, bounds


class DivergenceWarning(NfdiWarning):
    """A run that diverged and was returned rather than raised (``on_divergence="return"``)."""


class PreflightWarning(NfdiWarning):
    """A set-up that cannot work as given: the pre-flight check (nfdi.study.preflight)."""


class ExtractionError(NfdiError, RuntimeError):
    """The sector-nonlinearity extraction could not build an exact model."""


class ModelMismatchError(NfdiError, ValueError):
    """A saved model or result used with another robot, δ or structure."""


class NonFiniteStateError(NfdiError, ValueError):
    """A NaN or infinite state (or a quantity computed from it) given to a controller."""


class SerializationError(NfdiError, ValueError):
    """A model or result that cannot be saved or loaded."""


class OutputError(NfdiError, OSError):
    """An output folder that is a file, cannot be written, or is locked by another study."""


class DivergenceError(NfdiError, RuntimeError):
    """A closed loop diverged; ``partial_result`` holds everything up to the failure."""

    def __init__(self, message: str, partial_result: Any = None, step: int | None = None):
        super().__init__(message)
        self.partial_result = partial_result
        self.step = step

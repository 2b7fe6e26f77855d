"""pinsusp: MacPherson strut and double wishbone suspensions as Pinocchio models.

The Pinocchio-backed API is imported lazily, so that
``import pinsusp.lagrange`` (the independent reference formulation) does not
import Pinocchio.
"""

from __future__ import annotations

from importlib import import_module

from .errors import (
    DivergenceError,
    InputError,
    ModelFileError,
    PinsuspError,
    SimulationError,
    SingularityError,
    UnknownModelError,
    UnreachableError,
)

__version__ = "0.1.0"

__all__ = [
    "MODEL_NAMES",
    "DivergenceError",
    "InputError",
    "ModelFileError",
    "PinsuspError",
    "SimulationError",
    "SingularityError",
    "Suspension",
    "SuspensionData",
    "UnknownModelError",
    "UnreachableError",
    "__version__",
    "create_data",
    "load",
]

_LAZY = {
    "load": "model",
    "create_data": "model",
    "Suspension": "model",
    "SuspensionData": "model",
    "MODEL_NAMES": "model",
}


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

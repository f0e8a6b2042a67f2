"""pipsym: symbolic derivation to compiled kernels, and a runtime that simulates and sweeps any
kernel; the flagship is the pipe-in-pipe (drill string in a VIV riser) model (``pipsym.pip``).

The runtime needs no SymPy: kernels come precompiled from ``pipsym.generated`` (emitted by
``pipsym.derive``) or from a user's kernel module. Heavy submodules load on first use.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_LAZY = {
    "load": ("pipsym.kernels", "load"),
    "available_variants": ("pipsym.kernels", "available_variants"),
    "simulate": ("pipsym.result", "simulate"),
    "SimulationResult": ("pipsym.result", "SimulationResult"),
    "paper_groups": ("pipsym.pip", "paper_groups"),
    "ParameterError": ("pipsym.validation", "ParameterError"),
    "PlausibilityWarning": ("pipsym.validation", "PlausibilityWarning"),
    "run_sweep": ("pipsym.sweep", "run_sweep"),
    "open_sweep": ("pipsym.sweep", "open_sweep"),
    "lyapunov": ("pipsym.dynamics.lyapunov", "lyapunov"),
    "LyapunovResult": ("pipsym.dynamics.lyapunov", "LyapunovResult"),
}
_SUBMODULES = ("analysis", "integrate", "kernels", "pip", "plots", "plugins", "result", "sweep",
               "validation")

__all__ = ["__version__", *_LAZY]


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return importlib.import_module(f"pipsym.{name}")
    try:
        module, attr = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'pipsym' has no attribute {name!r}") from None
    return getattr(importlib.import_module(module), attr)

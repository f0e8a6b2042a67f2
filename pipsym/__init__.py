"""pipsym: the pipe-in-pipe (drill string in a VIV riser) model, derived symbolically and run fast.

The runtime needs no SymPy: kernels come precompiled from ``pipsym.generated`` (emitted by
``pipsym.derive``). Heavy submodules load on first use.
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
    "paper_groups": ("pipsym.params", "paper_groups"),
    "ParameterError": ("pipsym.params", "ParameterError"),
}

__all__ = ["__version__", *_LAZY]


def __getattr__(name: str) -> Any:
    try:
        module, attr = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'pipsym' has no attribute {name!r}") from None
    return getattr(importlib.import_module(module), attr)

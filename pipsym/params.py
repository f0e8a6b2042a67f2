"""The PIP model's parameters: an alias of :mod:`pipsym.pip.params` (kept for existing code).

The runtime knows no model; Tables 1-2, the builders and the validation table of the PIP model
live in the PIP layer, :mod:`pipsym.pip`.
"""

from __future__ import annotations

from .pip.params import *  # noqa: F403
from .pip.params import __all__, __doc__  # noqa: F401

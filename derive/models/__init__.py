"""Model definitions shipped with pipsym: the PIP model (:mod:`.pip`) and its variants
(:mod:`.variants`), declared with :mod:`derive.declare` like any user model."""

from . import pip, variants

__all__ = ["pip", "variants"]

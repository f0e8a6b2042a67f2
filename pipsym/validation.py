"""The one set of input checks of the runtime: every message names the input and its range.

Every user-facing entry point (parameter builders, ``simulate``, sweep definitions, the command
line) checks its inputs with these helpers, so a bad value always ends as a
:class:`ParameterError` of the same form::

    mu0 = -0.1 is out of range: allowed 0 <= mu0 < inf
    window = 0 is out of range: allowed 0 < window < inf
    n_workers = 0 is out of range: allowed integers >= 1

Values that are admissible but outside what a model was validated for raise a
:class:`PlausibilityWarning` (or, with ``strict=True``, a :class:`PlausibilityError`) through
:func:`plausible`.

Nothing here knows a model: model layers (``pipsym.pip``) build their tables of :class:`Bound`
from these pieces.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

__all__ = [
    "parse_assignments",
    "Bound",
    "ParameterError",
    "PlausibilityError",
    "PlausibilityWarning",
    "as_float",
    "check_bound",
    "check_choice",
    "check_int",
    "check_real",
    "fmt",
    "nonneg",
    "plausible",
    "positive",
    "range_error",
    "reject_unknown",
]


class ParameterError(ValueError):
    """An invalid input; the message names the input, its value and the allowed range."""


class PlausibilityError(ParameterError):
    """A value outside the range a model was validated for, with ``strict=True``."""


class PlausibilityWarning(UserWarning):
    """A value outside the range a model was validated for (admissible, but unexplored)."""


def fmt(x: float) -> str:
    """A number as in the messages (10 significant digits)."""
    return f"{x:.10g}"


class Bound(NamedTuple):
    """An interval ``low <(=) x <(=) high`` with its meaning (one row of a validation table)."""

    low: float
    high: float
    low_inclusive: bool
    high_inclusive: bool
    meaning: str

    def contains(self, x: float) -> bool:
        """Whether ``x`` lies in the interval (False for nan)."""
        lo = x >= self.low if self.low_inclusive else x > self.low
        hi = x <= self.high if self.high_inclusive else x < self.high
        return bool(lo and hi)

    def text(self, name: str) -> str:
        """The interval as ``low <= name < high``."""
        lo = "<=" if self.low_inclusive else "<"
        hi = "<=" if self.high_inclusive else "<"
        return f"{fmt(self.low)} {lo} {name} {hi} {fmt(self.high)}"


def positive(meaning: str) -> Bound:
    """``0 < x < inf``."""
    return Bound(0.0, math.inf, False, False, meaning)


def nonneg(meaning: str) -> Bound:
    """``0 <= x < inf``."""
    return Bound(0.0, math.inf, True, False, meaning)


def range_error(name: str, value: float, bound: Bound, note: str = "") -> ParameterError:
    """The error for ``value`` outside ``bound``."""
    msg = f"{name} = {fmt(value)} is out of range: allowed {bound.text(name)}"
    if not math.isfinite(value):
        msg += " (must be finite)"
    if note:
        msg += f" ({note})"
    return ParameterError(msg)


def as_float(name: str, value: object) -> float:
    """Coerce a real scalar (Python or NumPy) to float; anything else is a ParameterError."""
    if isinstance(value, str | bytes):
        raise ParameterError(f"{name} = {value!r} is not a real number")
    try:
        arr = np.asarray(value)
    except Exception as exc:  # any failure to read it is a bad value
        raise ParameterError(f"{name} = {value!r} is not a real number") from exc
    if arr.ndim != 0 or arr.dtype.kind not in "biuf":
        raise ParameterError(f"{name} = {value!r} is not a real number (expected a real scalar)")
    return float(arr)


def check_bound(name: str, value: float, bounds: Mapping[str, Bound] | Bound,
                note: str = "") -> float:
    """``value`` if finite and inside ``bounds[name]`` (or the Bound given), else the error."""
    bound = bounds if isinstance(bounds, Bound) else bounds[name]
    if not (math.isfinite(value) and bound.contains(value)):
        raise range_error(name, value, bound, note)
    return value


def check_real(name: str, value: Any, *, low: float = -math.inf, low_inclusive: bool = True,
               high: float = math.inf, high_inclusive: bool = True) -> float:
    """A finite real in ``[low, high]`` (ends open or closed), as float; else the error."""
    v = as_float(name, value)
    return check_bound(name, v, Bound(low, high, low_inclusive, high_inclusive, ""))


def check_int(name: str, value: Any, low: int) -> int:
    """An integer (not a bool) ``>= low``, as int; else the error."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
        raise ParameterError(f"{name} = {value!r} is out of range: allowed integers >= {low}")
    return int(value)


def check_choice(name: str, value: Any, allowed: Iterable[Any]) -> Any:
    """``value`` if it is one of ``allowed``; else the error listing them."""
    allowed = tuple(allowed)
    try:
        ok = value in allowed
    except TypeError:  # unhashable or incomparable
        ok = False
    if not ok:
        raise ParameterError(f"{name} = {value!r}: allowed {', '.join(map(repr, allowed))}")
    return value


def reject_unknown(given: Iterable[str], names: Sequence[str], what: str,
                   extra: str = "") -> None:
    """Raise a ParameterError naming the entries of ``given`` that are not in ``names``."""
    unknown = [str(n) for n in given if n not in names]
    if unknown:
        raise ParameterError(
            f"unknown parameter(s) {', '.join(unknown)} for {what}: "
            f"allowed {', '.join(names)}{extra}"
        )


def plausible(name: str, value: float, low: float, high: float, why: str, *,
              strict: bool = False, stacklevel: int = 3) -> float:
    """Warn (or with ``strict`` raise :class:`PlausibilityError`) if ``value`` lies outside the
    explored range ``[low, high]``; ``why`` says whose range it is (e.g. "the paper's Table 1").
    """
    if low <= value <= high:
        return value
    msg = (f"{name} = {fmt(value)} is outside {why} {fmt(low)} <= {name} <= {fmt(high)}; "
           "results there are not validated")
    if strict:
        raise PlausibilityError(msg)
    warnings.warn(msg, PlausibilityWarning, stacklevel=stacklevel)
    return value


def parse_assignments(items: Sequence[str] | None, what: str,
                      number: bool = True) -> dict[str, Any]:
    """``NAME=VALUE`` command-line items as a dict (values as floats, or as stripped strings
    with ``number=False``); a malformed item raises :class:`ParameterError` naming the option
    ``what`` and the item."""
    out: dict[str, Any] = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        if not sep:
            raise ParameterError(f"{what} {item!r}: use NAME=VALUE")
        if not number:
            out[name.strip()] = value.strip()
            continue
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise ParameterError(f"{what} {item!r}: {value!r} is not a number") from None
    return out

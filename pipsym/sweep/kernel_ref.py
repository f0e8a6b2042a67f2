"""Kernels by reference: the plain string (a shipped variant name or a module path) that sweep
definitions, stores and worker tasks carry instead of a module object."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType
from typing import Any

from ..kernels import Kernel, KernelError, available_variants, load
from ..validation import ParameterError

__all__ = ["cached_kernel", "kernel_ref"]


def kernel_ref(variant: Any) -> str:
    """The reference of a kernel: its variant name if shipped in ``pipsym.generated``, else the
    absolute path of its module file.

    Raises
    ------
    ParameterError
        Naming ``variant`` and the shipped variants, if it cannot be loaded.
    """
    if isinstance(variant, Kernel | ModuleType):
        module = variant.module if isinstance(variant, Kernel) else variant
        if module.__name__.startswith("pipsym.generated."):
            return str(module.VARIANT)
        return str(Path(module.__file__).resolve())
    text = str(variant)
    if text.endswith(".py") or isinstance(variant, Path):
        path = Path(text).resolve()
        if not path.is_file():
            raise ParameterError(f"variant = {text!r}: no kernel module at {path}")
        return str(path)
    known = available_variants()
    if text not in known:
        raise ParameterError(f"variant = {text!r} is not known: allowed {', '.join(known)}, or "
                             "the path of a kernel module (.py)")
    return text


def cached_kernel(ref: str) -> Kernel:
    """:func:`pipsym.kernels.load` of a reference, its errors as ``ParameterError`` naming
    the variant (``load`` executes a module file once per version of the file, not once per
    sweep point)."""
    try:
        return load(ref)
    except KernelError as err:
        raise ParameterError(f"variant = {ref!r}: {err}") from None

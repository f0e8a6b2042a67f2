"""A griffe extension: Sphinx cross-reference roles in docstrings become mkdocstrings links.

The project's NumPy-style docstrings refer to other objects with Sphinx roles
(``:func:`open_sweep```, ``:mod:`~pipsym.sweep.spec```, ``:class:`Kernel```), which
mkdocstrings would print literally. When the package is loaded, each role is resolved the way
Sphinx resolves it - as a member of the documenting object, then of each enclosing object up to
the top-level package, then as an absolute path - and replaced by a cross-reference
``[`name`][full.path]`` (``~`` shows only the last component); a private object (``_name``,
not rendered) becomes plain code. A role that names an object of another library (a dotted
name outside the documented packages, e.g. ``numpy.fft.rfft``) becomes plain code. A role
that cannot be resolved otherwise stays a cross-reference to what it says, so the strict build
fails on it with autorefs' "could not find cross-reference target" warning: a broken
reference in a docstring is an error, as in Sphinx's nitpicky mode.

Loaded by ``mkdocs.yml`` (the Python handler's ``extensions``).
"""

from __future__ import annotations

import re
from typing import Any

import griffe

ROLE = re.compile(
    r":(?:py:)?(?:mod|func|class|meth|attr|data|obj|exc|const):`(~?)(\.?)([^`<>\s]+)`")


def _exists(collection: Any, path: str) -> bool:
    try:
        collection[path]
    except (KeyError, ValueError, griffe.AliasResolutionError, griffe.CyclicAliasError):
        return False
    return True


def _private(path: str) -> bool:
    return any(part.startswith("_") and not part.startswith("__") for part in path.split("."))


def resolve(obj: griffe.Object, target: str, collection: Any) -> str | None:
    """The full path that ``target`` names from within ``obj``, or None when it names nothing."""
    scope: griffe.Object | None = obj
    while scope is not None:
        candidate = f"{scope.path}.{target}"
        if _exists(collection, candidate):
            return candidate
        scope = scope.parent
    return target if _exists(collection, target) else None


def rewrite(text: str, obj: griffe.Object, collection: Any, packages: set[str]) -> str:
    """``text`` with every Sphinx role replaced (see the module docstring)."""

    def replace(match: re.Match) -> str:
        short, _, target = match.groups()
        shown = target.rsplit(".", 1)[-1] if short else target
        full = resolve(obj, target, collection)
        if full is not None and _private(full):
            return f"`{shown}`"  # not in the rendered reference (filtered out)
        if full is not None:
            return f"[`{shown}`][{full}]"
        if "." in target and target.split(".", 1)[0] not in packages:
            return f"`{shown}`"  # another library's object
        return f"[`{shown}`][{target}]"  # unresolved: autorefs reports it

    return ROLE.sub(replace, text)


def _objects(obj: griffe.Object):
    yield obj
    for member in obj.members.values():
        if not member.is_alias:
            yield from _objects(member)


class SphinxRoles(griffe.Extension):
    """Rewrite Sphinx roles in the docstrings of every loaded package (see the module)."""

    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader, **kwargs: Any) -> None:
        packages = set(loader.modules_collection.members)
        for obj in _objects(pkg):
            if obj.docstring is not None and ":" in obj.docstring.value:
                obj.docstring.value = rewrite(obj.docstring.value, obj, loader.modules_collection,
                                              packages)

"""Model files: load a declared model from a Python file and derive it into a kernel.

A model file is plain Python that binds ``model`` (a :class:`~pipsym.derive.declare.Model` or a
:class:`~pipsym.derive.model.ModelDefinition`) or defines ``build()`` returning one
(``examples/*.py``). Errors in the user's own Python (a ``NameError``, a ``SyntaxError``, an
exception in ``build()``) come back as :class:`~pipsym.derive.model.ModelError` naming the file
and line, like the declaration errors.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from typing import Any

from .declare import Model
from .emit import write_kernel
from .model import ModelDefinition, ModelError

__all__ = ["derive_model", "load_model"]


def _where(err: BaseException, path: Path) -> str:
    """``line N: `` of the innermost frame of ``err`` inside the model file, if any."""
    if isinstance(err, SyntaxError) and err.lineno:
        return f"line {err.lineno}: "
    line = None
    tb = err.__traceback__
    while tb is not None:
        if Path(tb.tb_frame.f_code.co_filename) == path:
            line = tb.tb_lineno
        tb = tb.tb_next
    return f"line {line}: " if line else ""


def load_model(source: str | Path | Model | ModelDefinition | Any) -> ModelDefinition:
    """A ModelDefinition from a model file, a :class:`Model`, or a definition.

    A model file is Python that binds ``model`` (a :class:`Model` or ModelDefinition) or defines
    ``build()`` returning one.
    """
    if isinstance(source, ModelDefinition):
        return source
    if isinstance(source, Model):
        return source.build()
    path = Path(source)
    if not path.is_file():
        raise ModelError(f"no model file at {path}")
    name = f"pipsym_user_models.{path.stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ModelError(f"cannot load a model from {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
        obj = getattr(module, "model", None)
        if obj is None and callable(getattr(module, "build", None)):
            obj = module.build()
    except ModelError:
        raise
    except Exception as err:  # the user's Python: name the file and line, not a traceback
        raise ModelError(f"{path}: {_where(err, path)}{type(err).__name__}: {err}") from err
    if not isinstance(obj, (Model, ModelDefinition)):
        raise ModelError(f"{path}: a model file must bind `model` (a pipsym.derive.Model) or "
                         f"define build() returning one")
    if isinstance(obj, Model) and not obj.source:
        obj.source = path.name
    return load_model(obj)


def derive_model(source: str | Path | Model | ModelDefinition, out: str | Path) -> Path:
    """Derive a model (file, :class:`Model` or definition) into ``<out>/<name>.py``.

    The kernel is stamped like the shipped ones and loads with ``pipsym.load(path)``.
    """
    return write_kernel(load_model(source), out)

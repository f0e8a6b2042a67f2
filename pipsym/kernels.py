"""Load a kernel module (generated, or emitted by a user) and describe its interface.

The runtime knows a model only through this contract (docs/ARCHITECTURE.md): ``rhs``, ``jac``,
``events``, ``outputs`` and the name tuples. Nothing here imports SymPy.
"""

from __future__ import annotations

import importlib
import importlib.util
import pkgutil
import sys
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np

__all__ = ["Kernel", "KernelError", "available_variants", "load"]

_REQUIRED = ("rhs", "jac", "events", "outputs", "STATE_NAMES", "PARAM_NAMES", "OUTPUT_NAMES",
             "EVENT_NAMES", "ANGLE_OUTPUTS", "VARIANT", "OPTIONS", "MODEL_HASH", "GENERATOR_HASH")


class KernelError(ValueError):
    """A kernel cannot be found or does not follow the kernel contract."""


@dataclass(frozen=True)
class Kernel:
    """A loaded kernel module and its interface.

    Attributes
    ----------
    module : module
        The kernel module itself.
    name : str
        Its variant name.
    """

    module: ModuleType
    name: str

    @property
    def rhs(self):
        """``rhs(t, y, p, out)``, numba-compiled."""
        return self.module.rhs

    @property
    def jac(self):
        """``jac(t, y, p, out)``, numba-compiled."""
        return self.module.jac

    @property
    def events(self):
        """``events(t, y, p, out)``: switching functions."""
        return self.module.events

    @property
    def outputs(self):
        """``outputs(t, y, p, out)``: derived quantities."""
        return self.module.outputs

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(self.module.STATE_NAMES)

    @property
    def param_names(self) -> tuple[str, ...]:
        return tuple(self.module.PARAM_NAMES)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(self.module.OUTPUT_NAMES)

    @property
    def event_names(self) -> tuple[str, ...]:
        return tuple(self.module.EVENT_NAMES)

    @property
    def angle_outputs(self) -> tuple[int, ...]:
        return tuple(self.module.ANGLE_OUTPUTS)

    @property
    def n_states(self) -> int:
        return len(self.module.STATE_NAMES)

    @property
    def options(self) -> dict:
        return dict(self.module.OPTIONS)

    def check_params(self, p: np.ndarray) -> np.ndarray:
        """``p`` as a contiguous float64 vector of the right length, or a clear error."""
        p = np.ascontiguousarray(p, dtype=np.float64)
        if p.ndim != 1 or p.size != len(self.param_names):
            raise KernelError(
                f"{self.name}: the parameter vector must have {len(self.param_names)} entries "
                f"({', '.join(self.param_names)}), got shape {p.shape}"
            )
        return p

    def check_state(self, y: np.ndarray) -> np.ndarray:
        """``y`` as a contiguous float64 vector of the right length, or a clear error."""
        y = np.ascontiguousarray(y, dtype=np.float64)
        if y.ndim != 1 or y.size != self.n_states:
            raise KernelError(
                f"{self.name}: the state must have {self.n_states} entries "
                f"({', '.join(self.state_names)}), got shape {y.shape}"
            )
        if not np.all(np.isfinite(y)):
            bad = [self.state_names[i] for i in np.flatnonzero(~np.isfinite(y))]
            raise KernelError(f"{self.name}: the state has non-finite entries: {', '.join(bad)}")
        return y

    def eval_rhs(self, t: float, y: np.ndarray, p: np.ndarray) -> np.ndarray:
        """The right-hand side at one point (checked arguments; allocates)."""
        out = np.empty(self.n_states)
        self.rhs(float(t), self.check_state(y), self.check_params(p), out)
        return out

    def eval_jac(self, t: float, y: np.ndarray, p: np.ndarray) -> np.ndarray:
        """The Jacobian at one point (checked arguments; allocates)."""
        out = np.zeros((self.n_states, self.n_states))
        self.jac(float(t), self.check_state(y), self.check_params(p), out)
        return out

    def eval_outputs(self, t: float, y: np.ndarray, p: np.ndarray) -> dict[str, float]:
        """The derived quantities at one point, by name."""
        out = np.empty(max(len(self.output_names), 1))
        self.outputs(float(t), self.check_state(y), self.check_params(p), out)
        return dict(zip(self.output_names, out.tolist(), strict=False))


def available_variants() -> list[str]:
    """Names of the kernel modules shipped in ``pipsym.generated``."""
    import pipsym.generated as gen

    return sorted(m.name for m in pkgutil.iter_modules(gen.__path__) if not m.ispkg)


def _check(module: ModuleType, where: str) -> Kernel:
    missing = [n for n in _REQUIRED if not hasattr(module, n)]
    if missing:
        raise KernelError(f"{where} is not a pipsym kernel module: it lacks {', '.join(missing)}")
    return Kernel(module=module, name=str(module.VARIANT))


def load(variant: str | Path | ModuleType) -> Kernel:
    """Load a kernel by variant name, from a file path, or wrap an imported module.

    Parameters
    ----------
    variant : str, pathlib.Path or module
        A shipped variant name (``"pip_viv"``, see :func:`available_variants`), the path of a
        module written by ``pipsym.derive.write_kernel``, or such a module.

    Raises
    ------
    KernelError
        For an unknown name (listing the known ones), a missing file, or a module that does not
        follow the kernel contract.
    """
    if isinstance(variant, Kernel):
        return variant
    if isinstance(variant, ModuleType):
        return _check(variant, f"module {variant.__name__}")
    text = str(variant)
    if isinstance(variant, Path) or text.endswith(".py"):
        path = Path(text)
        if not path.is_file():
            raise KernelError(f"no kernel module at {path}")
        name = f"pipsym_user_kernels.{path.stem}"
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
        sys.modules[name] = module
        spec.loader.exec_module(module)  # type: ignore[union-attr]
        return _check(module, str(path))
    known = available_variants()
    if text not in known:
        raise KernelError(f"unknown variant {text!r}; known variants: {', '.join(known)}")
    return _check(importlib.import_module(f"pipsym.generated.{text}"), f"variant {text}")

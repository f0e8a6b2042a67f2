"""Load a kernel module (generated, or emitted by a user) and describe its interface.

The runtime knows a model only through this contract (docs/ARCHITECTURE.md): ``rhs``, ``jac``,
``events``, ``events_jac``, ``events_dt``, ``outputs``, the name tuples and ``METADATA`` (kernel
contract v2). Nothing here imports SymPy.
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


# METADATA of a module that does not declare it (hand-written kernels): the generic runtime.
_GENERIC_METADATA = {
    "family": None,
    "param_set": None,
    "description": "",
    "default_params": {},
    "param_ranges": {},
    "default_state": None,
    "angle_states": [],
    "drive": None,
}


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
    def events_jac(self):
        """``events_jac(t, y, p, out)``: d g_i / d y_j into ``out`` of shape (N_EVENTS, N_STATES).

        The switching-function gradients of the saltation matrix
        ``S = I + (f+ - f-) grad(g)^T / (grad(g) . f- + dg/dt)`` (issue 10).
        """
        return self._contract_v2("events_jac")

    @property
    def events_dt(self):
        """``events_dt(t, y, p, out)``: d g_i / dt into ``out`` of shape (N_EVENTS,)."""
        return self._contract_v2("events_dt")

    def _contract_v2(self, attr: str):
        try:
            return getattr(self.module, attr)
        except AttributeError:
            raise KernelError(
                f"kernel {self.name} has no {attr} (it predates kernel contract v2): "
                f"regenerate it with `pipsym derive`"
            ) from None

    @property
    def metadata(self) -> dict:
        """``METADATA`` of the module (generic defaults for modules that do not declare it)."""
        declared = getattr(self.module, "METADATA", {})
        return {**_GENERIC_METADATA, **declared}

    @property
    def family(self) -> str | None:
        """The runtime plug-in layer that knows this model (``None``: generic)."""
        return self.metadata["family"]

    @property
    def param_set(self) -> str | None:
        """Which parameter builder of the family applies."""
        return self.metadata["param_set"]

    @property
    def description(self) -> str:
        """The model's own description."""
        return self.metadata["description"]

    @property
    def default_params(self) -> dict[str, float]:
        """Numeric defaults the model declares (possibly empty)."""
        return dict(self.metadata["default_params"])

    @property
    def param_ranges(self) -> dict[str, tuple[float, float]]:
        """Declared closed ranges ``(lo, hi)``; unbounded sides are +-inf."""
        inf = float("inf")
        return {k: (-inf if lo is None else float(lo), inf if hi is None else float(hi))
                for k, (lo, hi) in self.metadata["param_ranges"].items()}

    @property
    def default_state(self) -> np.ndarray | None:
        """The declared default initial state, or ``None``."""
        y0 = self.metadata["default_state"]
        return None if y0 is None else np.array(y0, dtype=np.float64)

    @property
    def angle_states(self) -> tuple[str, ...]:
        """Names of the states that are angles."""
        return tuple(self.metadata["angle_states"])

    @property
    def drive(self) -> dict | None:
        """``{"frequency": param, "angle_states": [...]}`` of a periodically driven model."""
        drive = self.metadata["drive"]
        return None if drive is None else dict(drive)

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
    def event_switches(self) -> tuple[bool, ...]:
        """Per event: whether the vector field or its Jacobian changes across it (False: a
        Poincare section). Kernels emitted before ``EVENT_SWITCHES`` count every event."""
        return tuple(getattr(self.module, "EVENT_SWITCHES", (True,) * self.n_events))

    @property
    def angle_outputs(self) -> tuple[int, ...]:
        return tuple(self.module.ANGLE_OUTPUTS)

    @property
    def n_states(self) -> int:
        return len(self.module.STATE_NAMES)

    @property
    def n_events(self) -> int:
        return len(self.module.EVENT_NAMES)

    @property
    def n_outputs(self) -> int:
        return len(self.module.OUTPUT_NAMES)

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

    def eval_events(self, t: float, y: np.ndarray, p: np.ndarray) -> np.ndarray:
        """The switching functions at one point (checked arguments; allocates)."""
        out = np.empty(max(self.n_events, 1))
        self.events(float(t), self.check_state(y), self.check_params(p), out)
        return out[: self.n_events]

    def eval_events_jac(self, t: float, y: np.ndarray, p: np.ndarray) -> np.ndarray:
        """d g_i / d y_j at one point, shape (n_events, n_states) (allocates)."""
        out = np.zeros((max(self.n_events, 1), self.n_states))
        self.events_jac(float(t), self.check_state(y), self.check_params(p), out)
        return out[: self.n_events]

    def eval_events_dt(self, t: float, y: np.ndarray, p: np.ndarray) -> np.ndarray:
        """d g_i / dt at one point, shape (n_events,) (allocates)."""
        out = np.zeros(max(self.n_events, 1))
        self.events_dt(float(t), self.check_state(y), self.check_params(p), out)
        return out[: self.n_events]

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

    Notes
    -----
    A kernel is loaded once per process: by name, and by file as long as the file is unchanged
    (a regenerated file is loaded anew; its modification time and size are checked at every
    call).
    """
    if isinstance(variant, Kernel):
        return variant
    if isinstance(variant, ModuleType):
        return _check(variant, f"module {variant.__name__}")
    text = str(variant)
    if isinstance(variant, Path) or text.endswith(".py"):
        return _load_file(Path(text))
    hit = _LOADED.get(text)
    if hit is not None:
        return hit[1]
    known = available_variants()
    if text not in known:
        raise KernelError(f"unknown variant {text!r}; known variants: {', '.join(known)}")
    kernel = _check(importlib.import_module(f"pipsym.generated.{text}"), f"variant {text}")
    _LOADED[text] = (None, kernel)
    return kernel


_LOADED: dict[str, tuple[tuple[int, int] | None, Kernel]] = {}
"""Kernels loaded in this process: by variant name, and by resolved file path with the file's
(mtime, size) when it was loaded."""


def _load_file(path: Path) -> Kernel:
    """The kernel module at ``path``, executed once per version of the file: loading the same
    unchanged file again returns the same kernel (executing it again would make new numba
    dispatchers, and cost their cache loads, about 20 ms, at every call that names the file);
    a file changed since (regenerated after a model change) is loaded anew."""
    if not path.is_file():
        raise KernelError(f"no kernel module at {path}")
    stat = path.stat()
    key, stamp = str(path.resolve()), (stat.st_mtime_ns, stat.st_size)
    hit = _LOADED.get(key)
    if hit is not None and hit[0] == stamp:
        return hit[1]
    name = f"pipsym_user_kernels.{path.stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    sys.modules[name] = module
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    kernel = _check(module, str(path))
    _LOADED[key] = (stamp, kernel)
    return kernel

"""Build-time derivation of models (SymPy): energies -> M, C, K, Q -> numba kernels.

Installed as ``pipsym.derive``. The runtime (``pipsym``) never imports this package.

Layers, each usable alone:

* :mod:`.lagrange` -- a generic Lagrange engine (T, U, D, forces -> M, C, K, Q).
* :mod:`.scaling` -- generic non-dimensionalization (S, 1/w_s, groups), eqs. (28)-(31).
* :mod:`.model` -- the model-definition container and its dimensionless first-order system.
* :mod:`.declare` -- declare a model in one short file (:class:`Model`, :func:`derive_model`);
  :mod:`.mechanics` takes a ``sympy.physics.mechanics`` LagrangesMethod or KanesMethod.
* :mod:`.models.pip` -- the PIP model of Hou et al. (2024), with the model options of MODEL.md,
  declared like any other model; :mod:`.models.variants` -- the registered variants.
* :mod:`.emit` -- the numba printer, CSE and module writer; :mod:`.build` -- regenerate/check.
"""

from .declare import Model, Param
from .emit import kernel_source, load_kernel, write_kernel
from .lagrange import LagrangeSystem, lagrange
from .model import FirstOrderSystem, ModelDefinition, ModelError, first_order
from .modelfile import derive_model, load_model
from .models import pip, variants
from .models.pip import ModelOptions, build_pip_model
from .models.variants import VARIANTS, build_variant

__all__ = [
    "VARIANTS",
    "Model",
    "Param",
    "derive_model",
    "load_model",
    "FirstOrderSystem",
    "LagrangeSystem",
    "ModelDefinition",
    "ModelError",
    "ModelOptions",
    "build_pip_model",
    "build_variant",
    "first_order",
    "kernel_source",
    "lagrange",
    "load_kernel",
    "pip",
    "variants",
    "write_kernel",
]

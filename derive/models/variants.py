"""The list of model variants: each is one call of :func:`derive.models.pip.build_pip_model`.

Adding a variant means adding one entry here and running ``pipsym derive``.
"""

from __future__ import annotations

from collections.abc import Callable

from ..model import ModelDefinition, ModelError
from .pip import ModelOptions, build_pip_model

__all__ = ["VARIANTS", "build_variant", "variant_names"]

VARIANTS: dict[str, Callable[[], ModelDefinition]] = {
    # 5 DOF + wake, 12 states: the paper's PIP model in flow.
    "pip_viv": lambda: build_pip_model("pip_viv"),
    # Ur = 0 (no flow), 10 states; the paper's omega_s = 1, s = 1 convention is in the parameters.
    "pip_dry": lambda: build_pip_model("pip_dry", flow=False),
    # A single riser with its wake oscillator (Fig. 14's comparison), 6 states.
    "riser_viv": lambda: build_pip_model("riser_viv", drill_string=False),
    # The model options of MODEL.md section 6, one switch each.
    "pip_viv_e6": lambda: build_pip_model("pip_viv_e6", options=ModelOptions(normal="literal")),
    "pip_viv_e9": lambda: build_pip_model(
        "pip_viv_e9", options=ModelOptions(wake_denominator="velocity")),
    "pip_viv_e10": lambda: build_pip_model(
        "pip_viv_e10", options=ModelOptions(added_mass="literal")),
    "pip_viv_e14": lambda: build_pip_model(
        "pip_viv_e14", options=ModelOptions(clip_normal_force=True)),
    "riser_viv_e9": lambda: build_pip_model(
        "riser_viv_e9", drill_string=False, options=ModelOptions(wake_denominator="velocity")),
}


def variant_names() -> list[str]:
    """Names of all registered variants."""
    return list(VARIANTS)


def build_variant(name: str) -> ModelDefinition:
    """Build the model definition of a registered variant.

    Raises
    ------
    ModelError
        For an unknown name, listing the known ones.
    """
    try:
        factory = VARIANTS[name]
    except KeyError:
        raise ModelError(
            f"unknown variant {name!r}; known variants: {', '.join(VARIANTS)}"
        ) from None
    return factory()

"""PIP quantities of a :class:`pipsym.result.SimulationResult`: whirl, contact, regime.

The result object is model-neutral (states and outputs by name, solve_ivp-like); these read the
PIP kernels' outputs (``dchi``, ``chi``, ``contact``, ``Gamma``, ``v_r``) and groups::

    from pipsym import pip
    res = pipsym.simulate("pip_viv", pip.paper_groups(Ur=6, mu0=0.2, drive=1.04), t_end=1500)
    pip.mean_whirl_speed(res) / res.params["Omega_0"], pip.contact_fraction(res), pip.regime(res)
"""

from __future__ import annotations

import numpy as np

from ..result import SimulationResult
from .family import mean_angle_rate

__all__ = ["cf_amplitude", "classify_whirl", "contact", "contact_fraction", "gamma_ratio",
           "il_amplitude", "mean_whirl_speed", "regime", "slip_velocity", "whirl_speed"]


def whirl_speed(res: SimulationResult) -> np.ndarray:
    """Instantaneous whirl speed chi' (Fig. 9a)."""
    return res["dchi"]


def slip_velocity(res: SimulationResult) -> np.ndarray:
    """Tangential slip velocity v_r at the contact point (Figs. 9d, 10c)."""
    return res["v_r"]


def contact(res: SimulationResult) -> np.ndarray:
    """H(Delta): 1 in contact, 0 in free flight."""
    return res["contact"]


def gamma_ratio(res: SimulationResult) -> np.ndarray:
    """Gamma / R_0: 1 at contact (Fig. 5a)."""
    return res["Gamma"] / res.params["R_0"]


def mean_whirl_speed(res: SimulationResult) -> float:
    """(chi_end - chi_start) / window of the unwrapped whirl angle (Figs. 5b, 6a, 8a)."""
    return mean_angle_rate(res.output_names, res.raw, "chi")


def contact_fraction(res: SimulationResult) -> float:
    """Time fraction in contact over the observed window (the in-loop mean of H(Delta))."""
    return res.mean("contact") if "contact" in res.output_names else float("nan")


def cf_amplitude(res: SimulationResult) -> float:
    """Cross-flow riser amplitude (half peak-to-peak of y_r over the window)."""
    return res.amplitude("y_r")


def il_amplitude(res: SimulationResult) -> float:
    """In-line riser amplitude (x_r, about its mean drag offset)."""
    return res.amplitude("x_r")


def regime(res: SimulationResult) -> str:
    """Whirl regime from the mean whirl speed (see :func:`classify_whirl`)."""
    p = res.params
    return classify_whirl(mean_whirl_speed(res), p.get("Omega_0", 0.0),
                                   p["R_od"] / p["R_0"], contact_fraction(res))


def classify_whirl(mean_whirl_speed: float, drive: float, gap_ratio: float,
                   contact_fraction: float, tol: float = 0.15) -> str:
    """Name the whirl regime from the mean whirl speed chi' (normalized by the drive).

    ``"forward"`` (chi' ~ Omega_0), ``"backward"`` (chi' ~ -Omega_0 R_od/R_0, E7),
    ``"following"`` (continuous contact with mean chi' ~ 0, Fig. 9), ``"free"`` (no contact)
    or ``"mixed"``.
    """
    if drive <= 0:
        return "free" if contact_fraction < 0.01 else "mixed"
    r = mean_whirl_speed / drive
    if contact_fraction < 0.01:
        return "free"
    if abs(r - 1.0) < tol:
        return "forward"
    if abs(r + gap_ratio) < tol * gap_ratio:
        return "backward"
    if contact_fraction > 0.95 and abs(r) < tol:
        return "following"
    return "mixed"

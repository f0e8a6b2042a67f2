"""Initial states of the PIP kernels and the rule that carries the state along a sweep line.

Carrying the state from one sweep point to the next
---------------------------------------------------
The kernels are autonomous except for the drive: the torsion row contains the deformation
``theta = psi - Omega_0 tau`` and its rate ``psi' - Omega_0``, while ``psi`` itself (the
orientation of the eccentric mass) enters only through sin/cos. Restarting the next point with a
new Omega_0 at the old time would turn the drive change into a torsional deformation jump of
(Omega_new - Omega_old) t_final (several radians), and restarting at tau = 0 with the old psi
would do the same. :func:`carry` keeps the *physical* state continuous instead:

- positions, and every velocity in physical units (d/dt = w_s d/dtau: when Ur changes, w_s
  changes and the dimensionless velocities are multiplied by w_s_old / w_s_new);
- the torsional deformation theta and its physical rate (the drive speed changes
  quasi-statically, so the string's spin follows the drive: psi'_new = theta'_new + Omega_new);
- the orientation psi modulo 2 pi: with the drive angle phi = Omega_old t_final, the next point
  starts at tau_0 = (phi mod 2 pi) / Omega_new with psi_new = psi_old - 2 pi floor(phi / 2 pi),
  so that psi_new - Omega_new tau_0 = theta exactly and sin/cos psi are unchanged
  (:func:`pipsym.plugins.carry_drive_phase`). tau_0 lies in [0, 2 pi / Omega_new), so the clock
  never grows along a line, and a stroboscopic Poincare section at t = k 2 pi / Omega_new
  always samples the same drive phase (0 mod 2 pi). Only at Omega_new = 0 (no drive) is this
  impossible; then tau_0 = 0 and psi_new = theta (the eccentric mass turns by phi mod 2 pi, a
  small kick).

The wake variable q and dq/dt are carried the same way (physical time derivative).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..kernels import Kernel, load
from ..plugins import carry_drive_phase
from ..validation import ParameterError, check_choice
from .groups import Groups

__all__ = ["carry", "default_state", "random_state", "whirl_state"]

_TWO_PI = 2.0 * math.pi
Names = Sequence[str] | str | Kernel
"""A kernel (variant name, path or Kernel) or its state names."""


def _names(kernel: Any) -> tuple[str, ...]:
    """State names of a kernel (name, path, Kernel) or a sequence of names."""
    if isinstance(kernel, str | Kernel) or hasattr(kernel, "__fspath__"):
        return load(kernel).state_names
    return tuple(kernel)


def default_state(names: Names, groups: Groups) -> np.ndarray:
    """A reproducible start: drill string off-centre by half the gap, spinning at the drive
    speed, the wake variable at its limit-cycle amplitude 2, everything else at rest."""
    names = _names(names)
    y = np.zeros(len(names))
    d = groups.as_dict()
    if "x_d" in names:
        y[names.index("x_d")] = 0.5 * d["R_0"]
        y[names.index("dpsi")] = d["Omega_0"]
    if "q" in names:
        y[names.index("q")] = 2.0
    return y


def random_state(names: Names, groups: Groups, rng: np.random.Generator) -> np.ndarray:
    """A random initial condition (the paper's "random initial conditions", our choice).

    PIP variants: the drill-string centre uniform in the clearance disk |O_d - O_r| <= R_0,
    its velocity relative to the riser uniform in the disk of radius 2 Omega_0 R_0 (so either
    whirl direction can be seeded), psi uniform in [0, 2 pi), psi' = Omega_0; the riser
    uniform in [-0.05, 0.05]^2 (d_or units; 0.2 R_0 without flow) at rest; the wake
    variable on its limit cycle (amplitude 2, random phase). ``riser_viv``: riser as above,
    wake likewise.
    """
    names = _names(names)
    y = np.zeros(len(names))
    d = groups.as_dict()

    def disk(radius: float) -> tuple[float, float]:
        r = radius * math.sqrt(rng.uniform())
        a = rng.uniform(0.0, _TWO_PI)
        return r * math.cos(a), r * math.sin(a)

    a_r = 0.05 if groups.variant != "pip_dry" else 0.2 * d["R_0"]
    y[names.index("x_r")] = rng.uniform(-a_r, a_r)
    y[names.index("y_r")] = rng.uniform(-a_r, a_r)
    if "x_d" in names:
        R0, Om = d["R_0"], d["Omega_0"]
        dx, dy = disk(R0)
        y[names.index("x_d")] = y[names.index("x_r")] + dx
        y[names.index("y_d")] = y[names.index("y_r")] + dy
        vx, vy = disk(2.0 * max(Om, 1e-3) * R0)
        y[names.index("dx_d")] = vx
        y[names.index("dy_d")] = vy
        y[names.index("psi")] = rng.uniform(0.0, _TWO_PI)
        y[names.index("dpsi")] = Om
    if "q" in names:
        ph = rng.uniform(0.0, _TWO_PI)
        y[names.index("q")] = 2.0 * math.cos(ph)
        y[names.index("dq")] = -2.0 * math.sin(ph)
    return y


def whirl_state(names: Names, groups: Groups, kind: str = "backward") -> np.ndarray:
    """A state on a whirl orbit: the drill string touching the riser wall (Gamma = R_0, at
    chi = 0) and moving along it at the rolling-without-slip backward whirl speed
    chi' = -Omega_0 R_od / R_0 (E7), or at chi' = Omega_0 (``kind="forward"``); psi' =
    Omega_0, riser at rest, wake at amplitude 2. Use it as ``y0`` or a sweep's
    ``start="state"``.

    Raises
    ------
    ParameterError
        For a kernel without a drill string, or an unknown ``kind``.
    """
    names = _names(names)
    if "x_d" not in names:
        raise ParameterError(f"whirl_state needs a PIP variant with a drill string, not the "
                             f"states ({', '.join(names)})")
    check_choice("kind", kind, ("backward", "forward"))
    d = groups.as_dict()
    y = np.zeros(len(names))
    om = d["Omega_0"]
    rate = -om * d["R_od"] / d["R_0"] if kind == "backward" else om
    y[names.index("x_d")] = d["R_0"]
    y[names.index("dy_d")] = rate * d["R_0"]
    y[names.index("dpsi")] = om
    if "q" in names:
        y[names.index("q")] = 2.0
    return y


def carry(names: Names, y: np.ndarray, t: float, omega0_old: float, omega0_new: float,
          ws_ratio: float = 1.0) -> tuple[np.ndarray, float]:
    """The start (y0, tau_0) of the next continuation point from the previous final state.

    Parameters
    ----------
    names : sequence of str
        The kernel's state names (positions, then velocities).
    y, t : ndarray, float
        Final state and time of the previous point.
    omega0_old, omega0_new : float
        Drive speed Omega_0 of the previous and the next point (0 for ``riser_viv``).
    ws_ratio : float
        w_s_old / w_s_new (1 unless Ur changes): dimensionless velocities are rescaled so the
        physical velocities are continuous.

    Returns
    -------
    y0 : ndarray
    tau0 : float
        In [0, 2 pi / Omega_new): see the module docstring.
    """
    names = _names(names)
    n = len(names)
    y = np.asarray(y, dtype=float)
    if "psi" not in names:
        y0 = y.copy()
        y0[n // 2:] *= ws_ratio
        return y0, 0.0
    ip, idp = names.index("psi"), names.index("dpsi")
    y0, t0 = carry_drive_phase(y, t, omega0_old, omega0_new, (ip,))
    y0[n // 2:] = y[n // 2:] * ws_ratio
    y0[idp] = (y[idp] - omega0_old) * ws_ratio + omega0_new
    return y0, t0

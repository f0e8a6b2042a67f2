"""State checks and the stable RK4 step of the PIP kernels (their linear modes)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..validation import ParameterError, as_float, fmt
from .groups import Groups
from .names import FLOW_VARIANTS, STATE_NAMES, check_variant

__all__ = ["RK4_STABILITY_RADIUS", "check_rk4_step", "check_state", "default_dt",
           "max_stable_rk4_step", "rk4_step_limits"]

# --------------------------------------------------------------------------------------------
# State and step checks
# --------------------------------------------------------------------------------------------


def check_state(variant: str, y: Any) -> np.ndarray:
    """Check a state vector for a variant and return it as a new float64 array.

    Parameters
    ----------
    variant : str
        Kernel variant; the expected length is ``len(STATE_NAMES[variant])`` (12, 10, 6).
    y : array_like
        The state, positions then velocities (:data:`STATE_NAMES`).

    Raises
    ------
    ParameterError
        If ``y`` is not a one-dimensional real vector of the expected length (the message names
        the expected length and the state names) or has a non-finite entry (named).
    """
    variant = check_variant(variant)
    names = STATE_NAMES[variant]
    n = len(names)
    expected = f"expected {n} for variant {variant!r}: ({', '.join(names)})"
    try:
        arr = np.array(y, dtype=np.float64, copy=True)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ParameterError(f"state y is not a real vector; {expected}") from exc
    if arr.ndim != 1:
        raise ParameterError(f"state y has shape {arr.shape}, {expected}")
    if arr.shape[0] != n:
        raise ParameterError(f"state y has length {arr.shape[0]}, {expected}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        i = int(bad[0])
        raise ParameterError(
            f"state y[{i}] = {names[i]} = {fmt(float(arr[i]))} is not finite "
            f"(variant {variant!r} needs {n} finite values)"
        )
    return arr


RK4_STABILITY_RADIUS: float = 2.6
"""Radius of a closed half-disk {|z| <= r, Re z <= 0} inside RK4's stability region.

RK4's amplification factor is R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24; |R| <= 1 reaches 2.785 on
the negative real axis and 2 sqrt(2) = 2.828 on the imaginary axis, but only 2.6156 at 122.7
degrees (arg z), the narrowest direction in the left half-plane. 2.6 keeps a 0.6% margin.
"""


def _mode_bound(omega: float, zeta: float) -> float:
    """Upper bound omega (zeta + sqrt(1 + zeta^2)) on |lambda| of z'' + 2 zeta omega z' +
    omega^2 z = 0, valid for every zeta >= 0 (underdamped |lambda| = omega; overdamped
    omega (zeta + sqrt(zeta^2 - 1)))."""
    w, z = np.float64(omega), np.float64(zeta)
    return float(w * (z + np.sqrt(1.0 + z * z)))


def _step(c: float, rate: float) -> float:
    """c / rate with c / 0 = inf and c / inf = 0."""
    with np.errstate(all="ignore"):
        return float(np.float64(c) / np.float64(rate)) if rate > 0.0 else math.inf


def rk4_step_limits(groups: Groups, *, normal_force: float | None = None) -> dict[str, float]:
    """Largest stable RK4 step (in tau) of each linear mode: mode name -> dt_max.

    Each mode z'' + 2 zeta omega z' + omega^2 z = 0 has eigenvalues with Re <= 0 and
    |lambda| <= omega (zeta + sqrt(1 + zeta^2)); RK4 is stable for |h lambda| <= 2.6 in every
    such direction (:data:`RK4_STABILITY_RADIUS`), so

        dt_max = 2.6 / (omega (zeta + sqrt(1 + zeta^2))).

    Modes (PIP variants):

    - ``"contact"``: during contact the relative normal coordinate Delta obeys
      Delta'' = -k (Omega_rb^2 Delta + 2 zeta_rb Omega_rb Delta'), k = 1 + eta_m + e*^2/j
      (inverse masses of the drill string, at most 1 + e*^2/j with the eccentric-mass coupling,
      j = (R_id^2 + R_od^2)/2, and of the riser, eta_m, in drill-string units), so
      omega = Omega_rb sqrt(k), zeta = zeta_rb sqrt(k). This is the stiffest linear mode.
    - ``"drill_lateral"`` (Omega_ld, zeta_ld + zeta_lf1), ``"torsion"`` (Omega_td, zeta_td),
      ``"riser"`` (Omega_lr, zeta_lr + zeta_lf2); ``riser_viv``: ``"riser"``.
    - ``"wake"`` (flow variants): frequency 1 with |eps|/2 as damping (the van der Pol
      oscillator's linear part, an estimate: it is self-excited).
    - ``"friction"`` (only if ``normal_force`` is given): in the stick zone |v_r| < v_st the
      regularized friction is a damper of rate mu0 f_n / v_st on the slip velocity, whose
      inverse mass is at most (sqrt(1 + e*^2/j) + R_od/sqrt(j))^2 + eta_m; a real eigenvalue
      lambda = -(mu0 f_n / v_st) * that, stable for h |lambda| <= 2.6. It depends on the contact
      force, so it is not part of the default bound, but with the paper's V_st it can be
      stiffer than the contact spring (e.g. Ur = 6, mu0 = 0.2, f_n = 10: dt_max = 1.9e-4
      against 6.6e-3 for the contact).

    Parameters
    ----------
    groups : Groups
    normal_force : float, optional
        The largest dimensionless contact force f_n expected (>= 0).
    """
    if not isinstance(groups, Groups):
        raise ParameterError(f"groups = {groups!r} is not a pipsym.pip.Groups")
    g = groups
    limits: dict[str, float] = {}
    c = RK4_STABILITY_RADIUS
    with np.errstate(all="ignore"):
        if g.variant == "riser_viv":
            limits["riser"] = _step(c, _mode_bound(g.Omega_lr, g.zeta_lr))
        else:
            R_id, R_od, e = np.float64(g.R_id), np.float64(g.R_od), np.float64(g.e_star)
            j = (R_id * R_id + R_od * R_od) / 2.0
            ej = e * e / j if e > 0.0 else np.float64(0.0)
            sk = float(np.sqrt(1.0 + g.eta_m + ej))
            limits["contact"] = _step(c, _mode_bound(g.Omega_rb * sk, g.zeta_rb * sk))
            limits["drill_lateral"] = _step(c, _mode_bound(g.Omega_ld, g.zeta_ld + g.zeta_lf1))
            limits["torsion"] = _step(c, _mode_bound(g.Omega_td, g.zeta_td))
            limits["riser"] = _step(c, _mode_bound(g.Omega_lr, g.zeta_lr + g.zeta_lf2))
            if normal_force is not None:
                fn = as_float("normal_force", normal_force)
                if not (math.isfinite(fn) and fn >= 0.0):
                    raise ParameterError(
                        f"normal_force = {fmt(fn)} is out of range: "
                        f"allowed 0 <= normal_force < inf"
                    )
                inv_mass = (np.sqrt(1.0 + ej) + R_od / np.sqrt(j)) ** 2 + g.eta_m
                rate = float(np.float64(g.mu0) * fn / g.v_st * inv_mass)
                limits["friction"] = _step(c, rate)
        if g.variant in FLOW_VARIANTS:
            limits["wake"] = _step(c, _mode_bound(1.0, abs(g.eps) / 2.0))
    return limits


def max_stable_rk4_step(groups: Groups, *, normal_force: float | None = None) -> float:
    """Conservative largest stable RK4 step in tau: the minimum of :func:`rk4_step_limits`.

    For the PIP variants this is the contact mode,

        dt_max = 2.6 / (Omega_rb sqrt(k) (zeta_rb sqrt(k) + sqrt(1 + k zeta_rb^2))),
        k = 1 + eta_m + e_star^2 / j,  j = (R_id^2 + R_od^2) / 2,

    e.g. 6.62e-3 for Table 2 at Ur = 6 (Omega_rb = 331.6) and 2.20e-3 (seconds) at Ur = 0.
    Linear stability only: it does not bound the error, and it ignores the stick-zone friction
    unless ``normal_force`` is given (see :func:`rk4_step_limits`).
    """
    return min(rk4_step_limits(groups, normal_force=normal_force).values())


_MODE_TEXT = {
    "contact": "the contact stiffness",
    "drill_lateral": "the drill-string lateral mode",
    "torsion": "the torsional mode",
    "riser": "the riser mode",
    "wake": "the wake oscillator",
    "friction": "the stick-zone friction",
}


def check_rk4_step(groups: Groups, dt: float, *, normal_force: float | None = None) -> float:
    """Raise if a fixed RK4 step ``dt`` (in tau) exceeds :func:`max_stable_rk4_step`.

    Returns
    -------
    float
        The stable limit dt_max.

    Raises
    ------
    ParameterError
        ``dt = ... is too large for the contact stiffness: RK4 is stable for dt <= ...
        (Omega_rb = ...)`` (or the mode that limits), or dt not finite and positive.
    """
    dt = as_float("dt", dt)
    if not (math.isfinite(dt) and dt > 0.0):
        raise ParameterError(f"dt = {fmt(dt)} is out of range: allowed 0 < dt < inf")
    limits = rk4_step_limits(groups, normal_force=normal_force)
    mode = min(limits, key=limits.__getitem__)
    dt_max = limits[mode]
    if dt > dt_max:
        g = groups
        if mode == "contact":
            detail = (
                f"Omega_rb = {g.Omega_rb:.6g}, zeta_rb = {g.zeta_rb:.6g}, eta_m = {g.eta_m:.6g}"
            )
        elif mode == "friction":
            detail = f"mu0 = {g.mu0:.6g}, f_n = {normal_force:.6g}, v_st = {g.v_st:.6g}"
        elif mode == "wake":
            detail = f"eps = {g.eps:.6g}"
        else:
            key = {"drill_lateral": "Omega_ld", "torsion": "Omega_td", "riser": "Omega_lr"}[mode]
            detail = f"{key} = {g[key]:.6g}"
        raise ParameterError(
            f"dt = {fmt(dt)} is too large for {_MODE_TEXT[mode]}: RK4 is stable for "
            f"dt <= {dt_max:.6g} ({detail})"
        )
    return dt_max


DEFAULT_STEP_FRACTION = 0.3
"""Default RK4 step as a fraction of :func:`max_stable_rk4_step` (the sweep default, justified by
``benchmarks/bench_work_precision.py``)."""


STEPS_PER_PERIOD = 50
"""Accuracy floor of the default RK4 step: at least this many steps per period of the fastest
free linear mode (the wake oscillator's frequency 1 in flow, Omega_ld, Omega_td, Omega_lr; the
contact spring is a stability limit, not a mode to resolve)."""


def default_dt(groups: Groups) -> float:
    """RK4 step: 30 % of the stability limit of the stiffest mode, and at least
    :data:`STEPS_PER_PERIOD` steps per period of the fastest mode.

    In the PIP variants the contact mode's stability limit is far below the accuracy floor and
    sets the step. The single riser (``riser_viv``) has no contact: its stability limit alone
    (about 0.75 at Ur = 6) gives 8 steps per wake period, where the nonlinear van der Pol
    damping eps (q^2 - 1) of the self-excited wake drives RK4 unstable (a blow-up within 20 time
    units); the accuracy floor (2 pi / 50 = 0.126 at Ur >= 5) prevents it.
    """
    g = groups
    omegas = [1.0] if "eps" in g.as_dict() else []  # the wake oscillator's frequency (flow)
    omegas += [g[k] for k in ("Omega_ld", "Omega_td", "Omega_lr")
               if k in g.as_dict()]
    accuracy = 2.0 * math.pi / (STEPS_PER_PERIOD * max(omegas))
    return min(DEFAULT_STEP_FRACTION * max_stable_rk4_step(g), accuracy)


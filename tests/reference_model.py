r"""Independent hand transcription of the dimensionless PIP model (test oracle).

This module is the oracle against which the SymPy-generated kernels in
``pipsym.generated`` are tested.  It was written from the paper (Hou, Long, Meng,
Liu, *Nonlinear coupled motions of a pipe-in-pipe system experiencing
vortex-induced vibrations*, Nonlinear Dyn. 2024, sections 2-2.4) and from
``MODEL.md`` (sections 3, 4 and the errata E1-E14) only; it deliberately shares no
code with ``derive/`` or ``generated/``.

Everything is plain scalar Python on ``math`` so that the functions can be called
directly from Python *and* compiled with ``numba.njit`` (the helpers are marked
with :func:`numba.extending.register_jitable`, which leaves them ordinary Python
functions but lets jitted code call them).

Derivation (checked against the dimensional equations (1)-(26))
================================================================

Scaling (28)-(29): ``X = s x`` with ``s = d_or``, angles unscaled,
``tau = w_s t``, ``' = d/dtau``, so ``dX/dt = s w_s x'``,
``d2X/dt2 = s w_s^2 x''``, ``Omega_k = w_k / w_s``.

Drill-string translation.  Lagrange's equation for ``X_d`` from (1)-(3):
``d/dt dT/dX_d' = m_d (X_d'' - e Psi'' sin Psi - e Psi'^2 cos Psi)``, hence

    m_d X_d'' - m_d e sin Psi Psi'' + (c_ld + c_lf) X_d' - c_lf X_r' + k_ld X_d
        = F_dx + m_d e Psi'^2 cos Psi .

Dividing by ``m_d s w_s^2`` and using (11)-(12) (``c_ld/(m_d w_s) = 2 zeta_ld
Omega_ld``, ``c_lf/(m_d w_s) = 2 zeta_lf1 Omega_ld``, ``k_ld/(m_d w_s^2) =
Omega_ld^2``) gives, with ``e* = e/s`` and ``f = F/(m_d s w_s^2)``,

    x_d'' - e* sin psi psi'' + 2 (zeta_ld + zeta_lf1) Omega_ld x_d'
        - 2 zeta_lf1 Omega_ld x_r' + Omega_ld^2 x_d = f_dx + e* psi'^2 cos psi

and the same in ``y`` with ``+e* cos psi psi''`` and ``e* psi'^2 sin psi``.

Drill-string rotation.  ``dT/dPsi' = m_d e (-sin Psi X_d' + cos Psi Y_d')
+ (J_d + m_d e^2) Psi'``; the velocity-product terms of its time derivative
cancel exactly against ``dT/dPsi = -m_d e Psi' (cos Psi X_d' + sin Psi Y_d')``,
so

    (J_d + m_d e^2) Psi'' + m_d e (-sin Psi X_d'' + cos Psi Y_d'')
        + (c_td + c_tf)(Psi' - w0) + k_td (Psi - w0 t) = T_d

(the ``w0`` terms are the ones (10) moves into ``Q``; ``Theta = Psi - w0 t``).
With ``J_d = m_d (r_id^2 + r_od^2)/2 = m_d s^2 j``, ``j = (R_id^2 + R_od^2)/2``,
dividing by ``J_d w_s^2``: ``m_d e^2/J_d = e*^2/j``, ``m_d e s/J_d = e*/j``,
``(c_td + c_tf)/(J_d w_s) = 2 zeta_td Omega_td``, ``k_td/(J_d w_s^2) =
Omega_td^2``, ``w0 t = Omega_0 tau``.  **Torque scaling**: (19) gives
``T_d = -r_od mu F_n``, so

    T_d / (J_d w_s^2) = -r_od mu F_n / (m_d s^2 j w_s^2) = -(R_od / j) mu f_n .

Riser.  ``m_rs X_r'' + (c_lr + c_lf) X_r' - c_lf X_d' + k_lr X_r = F_VX - F_dx``
(24).  Dividing by ``m_rs s w_s^2``: damping ``2 (zeta_lr + zeta_lf2) Omega_lr``
and coupling ``2 zeta_lf2 Omega_lr`` by (12); the contact reaction becomes
``(m_d/m_rs) f_dx = eta_m f_dx`` -- ``eta_m`` must be ``m_d/m_rs`` (erratum E8)
because ``f`` was scaled with ``m_d``.  **Riser fluid coefficient**: by (24)
``F_VX = rho d_or L V^2 C_VX / 2`` and ``w_s = 2 pi St V/d_or`` (23), so
``V^2/w_s^2 = d_or^2/(4 pi^2 St^2)`` and

    F_VX / (m_rs s w_s^2) = rho L d_or^2 C_VX / (8 pi^2 St^2 m_rs) .

With ``m_rs = m_r + m_ar = m_ar (1 + m*)`` (27) and ``m_ar = C_a rho pi d^2 L/4``
(E10, potential flow), ``rho L d^2 / m_ar = 4/(C_a pi)`` and

    c_V = 1 / (2 C_a pi^3 St^2 (1 + m*)) ;

with the literal ``m_ar = C_a rho d^2 L/4`` the factor is ``4/C_a`` and ``c_V =
1/(2 C_a pi^2 St^2 (1 + m*))``.  In (25)-(26), ``X_r'/V = s w_s x_r'/V = 2 pi St
x_r' = w x_r'``, ``U/V = u`` with ``u_x = 1 - w x_r'``, ``u_y = -w y_r'``; so
``C_VX = C_VL u (w y_r') + C_DM u u_x + alpha C_VL^2 u_x |u_x|`` and
``C_VY = C_VL u u_x - C_DM u (w y_r')``.  These agree with (21)-(22): with
``sin beta = U_y/U`` the lift term ``-C_VL U^2 sin beta = C_VL U Y_r'``.
``Omega_lr = w_lr d_or/(2 pi St V) = 1/(St Ur)``.

Contact.  ``gamma = |O_d - O_r| = s Gamma``, ``delta = s Delta``,
``F_n/(m_d s w_s^2) = Omega_rb^2 Delta + 2 zeta_rb Omega_rb v_n`` by (11)-(12)
(``k_rb = m_d w_rb^2``, ``c_rb = 2 m_d w_rb zeta_rb``), ``V_r/(s w_s) = v_r =
-(x_d'-x_r') sin chi + (y_d'-y_r') cos chi + R_od psi'``, ``v_st = V_st/(s w_s)``.
Geometry: the drill-string surface point at ``O_d + r_od n`` moves with
``v_d + Psi' r_od t`` (``t = (-sin chi, cos chi)``), so ``V_r`` is the slip, the
friction on the drill string is ``-F_tau t`` (the sin/cos signs of (19)) and its
moment about ``O_d`` is ``-r_od F_tau``; the riser gets ``-(F_dx, F_dy)``.  The
friction power ``-mu f_n v_r`` is then never positive for ``f_n >= 0`` (checked in
``tests/test_reference_model.py``).

Wake (23).  With ``d/dt = w_s d/dtau`` and ``X_r'' = d_or w_s^2 x_r''``, dividing
by ``w_s^2``: ``kappa w_s^4 d X_r'' q / (w_s^4 d^2 + X_r''^2) / w_s^2 =
kappa x_r'' q / (1 + x_r''^2)`` and ``(A/d) Y_r''/w_s^2 = A y_r''``:

    q'' + eps (q^2 - 1) q' + q - kappa x_r'' q / (1 + x_r''^2) = A y_r'' ,

which is (32) except for ``x_r''^2`` in the denominator (E9; (32) prints
``x_r'^2``, available as ``wake_denominator="velocity"``).

All of this agrees with MODEL.md section 4.

The drill-string mass block
===========================
The three drill-string rows are ``M a = r`` with ``a = (x_d'', y_d'', psi'')``,

    M = [[1, 0, -e* sin psi], [0, 1, e* cos psi],
         [-(e*/j) sin psi, (e*/j) cos psi, 1 + e*^2/j]]

and ``r`` everything else moved to the right.  It is solved by hand elimination
(Schur complement on the 2x2 identity block): rows 1, 2 give
``x_d'' = r1 + e* sin psi psi''`` and ``y_d'' = r2 - e* cos psi psi''``;
substituting in row 3 the ``e*^2/j`` terms cancel (``det M = 1``), leaving

    psi'' = r3 + (e*/j) (sin psi r1 - cos psi r2) .

The riser rows contain no drill-string accelerations, so the riser
accelerations are explicit, and the wake row uses them (same instant).

Conventions at the edges
========================
* ``H(Delta) = 1`` for ``Delta >= 0`` (Sect. 3.2), so at ``Delta = 0`` exactly
  ``f_n = 2 zeta_rb Omega_rb v_n`` (SymPy's ``Heaviside(0)`` would be 1/2).
* For ``Delta < 0`` the contact force is exactly 0; ``Gamma = 0`` only occurs
  there (``R_0 > 0``); the unit normal then falls back to (1, 0) to stay finite.
* E6 "literal" divides by ``R_0`` in (16), and that ``chi`` is used everywhere
  it appears: ``v_n`` (15), ``v_r`` (18) and the force directions (19).
* ``mu(v)`` at ``v = 0`` outside a stick band (``v_st = 0``) is 0.
* ``riser_viv`` is the riser rows without contact and without drilling fluid
  (no ``zeta_lf2``); ``c_V`` needs ``V > 0``, so ``Ur = 0`` runs use ``pip_dry``.
* Parameters must satisfy ``R_0 > 0``, ``v_st > 0``, ``j > 0``, ``C_a St > 0``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

try:  # pragma: no cover - numba is a hard dependency of pipsym
    from numba.extending import register_jitable as _jitable
except ImportError:  # pragma: no cover

    def _jitable(fn):  # type: ignore[no-redef]
        return fn


__all__ = [
    "OPTION_VARIANTS",
    "PARAM_NAMES",
    "STATE_NAMES",
    "branch_signature",
    "contact_quantities",
    "fluid_coefficients",
    "friction_coefficient",
    "make_reference",
    "rhs_pip_dry",
    "rhs_pip_viv",
    "rhs_riser_viv",
    "riser_force_coefficient",
]

_PIP_DRY_PARAMS = (
    "Omega_ld",
    "Omega_td",
    "Omega_lr",
    "Omega_rb",
    "Omega_0",
    "zeta_ld",
    "zeta_td",
    "zeta_lr",
    "zeta_lf1",
    "zeta_lf2",
    "zeta_rb",
    "mu0",
    "v_st",
    "e_star",
    "R_id",
    "R_od",
    "R_0",
    "eta_m",
)
_FLUID_PARAMS = ("St", "C_L0", "C_D0", "alpha", "eps", "kappa", "A", "m_star", "C_a")

#: Parameter order of ``p`` per base variant (transcribed from ARCHITECTURE.md).
PARAM_NAMES: dict[str, tuple[str, ...]] = {
    "pip_viv": _PIP_DRY_PARAMS + _FLUID_PARAMS,
    "pip_dry": _PIP_DRY_PARAMS,
    "riser_viv": ("Omega_lr", "zeta_lr") + _FLUID_PARAMS,
}

#: State order of ``y`` per base variant (positions, then velocities).
STATE_NAMES: dict[str, tuple[str, ...]] = {
    "pip_viv": (
        "x_d", "y_d", "psi", "x_r", "y_r", "q",
        "dx_d", "dy_d", "dpsi", "dx_r", "dy_r", "dq",
    ),
    "pip_dry": ("x_d", "y_d", "psi", "x_r", "y_r", "dx_d", "dy_d", "dpsi", "dx_r", "dy_r"),
    "riser_viv": ("x_r", "y_r", "q", "dx_r", "dy_r", "dq"),
}

DEFAULT_OPTIONS: dict[str, object] = {
    "normal": "unit",
    "wake_denominator": "acceleration",
    "added_mass": "potential",
    "clip_normal_force": False,
}

#: Generated module name -> (base variant, full option dict).
OPTION_VARIANTS: dict[str, tuple[str, dict[str, object]]] = {
    "pip_viv": ("pip_viv", dict(DEFAULT_OPTIONS)),
    "pip_dry": ("pip_dry", dict(DEFAULT_OPTIONS)),
    "riser_viv": ("riser_viv", dict(DEFAULT_OPTIONS)),
    "pip_viv_e6": ("pip_viv", {**DEFAULT_OPTIONS, "normal": "literal"}),
    "pip_viv_e9": ("pip_viv", {**DEFAULT_OPTIONS, "wake_denominator": "velocity"}),
    "pip_viv_e10": ("pip_viv", {**DEFAULT_OPTIONS, "added_mass": "literal"}),
    "pip_viv_e14": ("pip_viv", {**DEFAULT_OPTIONS, "clip_normal_force": True}),
    # not required by ARCHITECTURE.md; tested when the generator provides them
    "riser_viv_e9": ("riser_viv", {**DEFAULT_OPTIONS, "wake_denominator": "velocity"}),
    "riser_viv_e10": ("riser_viv", {**DEFAULT_OPTIONS, "added_mass": "literal"}),
    "pip_dry_e6": ("pip_dry", {**DEFAULT_OPTIONS, "normal": "literal"}),
    "pip_dry_e14": ("pip_dry", {**DEFAULT_OPTIONS, "clip_normal_force": True}),
}


# ---------------------------------------------------------------------------
# Scalar building blocks (jitable)
# ---------------------------------------------------------------------------
@_jitable
def friction_coefficient(v: float, mu0: float, v_st: float) -> float:
    """Regularized Coulomb friction coefficient, Fig. 3c / eq. (17).

    Parameters
    ----------
    v : float
        Dimensionless slip velocity ``v_r`` (18).
    mu0 : float
        Sliding friction coefficient.
    v_st : float
        Dimensionless stick velocity ``V_st/(d_or w_s)``.

    Returns
    -------
    float
        ``mu0 v / v_st`` for ``|v| <= v_st``, else ``mu0 sign(v)``.
    """
    if v_st > 0.0 and abs(v) <= v_st:
        return mu0 * v / v_st
    if v > 0.0:
        return mu0
    if v < 0.0:
        return -mu0
    return 0.0


@_jitable
def _contact(xd, yd, xr, yr, dxd, dyd, dpsi, dxr, dyr,
             Omega_rb, zeta_rb, mu0, v_st, R_od, R_0, normal_literal, clip):
    """Contact kinematics and normal force, eqs. (13)-(18) (+ E6, E14).

    Returns ``(Gamma, Delta, cos chi, sin chi, v_n, v_r, mu, f_n)``; ``f_n`` is
    exactly 0 when ``Delta < 0`` (no division happens on that path that could
    produce NaN; the unit normal falls back to (1, 0) at ``Gamma = 0``).
    """
    rx = xd - xr
    ry = yd - yr
    gamma = math.sqrt(rx * rx + ry * ry)
    delta = gamma - R_0
    if normal_literal:
        cc = rx / R_0
        sc = ry / R_0
    elif gamma > 0.0:
        cc = rx / gamma
        sc = ry / gamma
    else:
        cc = 1.0
        sc = 0.0
    wx = dxd - dxr
    wy = dyd - dyr
    v_n = wx * cc + wy * sc
    v_r = -wx * sc + wy * cc + dpsi * R_od
    mu = friction_coefficient(v_r, mu0, v_st)
    f_n = 0.0
    if delta >= 0.0:
        f_n = Omega_rb * Omega_rb * delta + 2.0 * zeta_rb * Omega_rb * v_n
        if clip and f_n < 0.0:
            f_n = 0.0
    return gamma, delta, cc, sc, v_n, v_r, mu, f_n


@_jitable
def fluid_coefficients(dxr: float, dyr: float, q: float, St: float, C_L0: float,
                       C_D0: float, alpha: float) -> tuple[float, float]:
    """Dimensionless hydrodynamic coefficients ``(C_VX, C_VY)``, eqs. (20)-(26).

    Parameters
    ----------
    dxr, dyr : float
        Dimensionless riser velocities ``x_r'``, ``y_r'``.
    q : float
        Wake variable.
    St, C_L0, C_D0, alpha : float
        Strouhal number and force-coefficient parameters (Table 2).

    Returns
    -------
    tuple of float
        ``C_VX = C_VL u (w y_r') + C_DM u u_x + alpha C_VL^2 u_x |u_x|`` and
        ``C_VY = C_VL u u_x - C_DM u (w y_r')`` with ``w = 2 pi St``,
        ``u_x = 1 - w x_r'``, ``u = |(u_x, -w y_r')|``.
    """
    w = 2.0 * math.pi * St
    ux = 1.0 - w * dxr
    wy = w * dyr
    u = math.sqrt(ux * ux + wy * wy)
    c_vl = 0.5 * q * C_L0
    c_dm = C_D0 - 0.5 * alpha * C_L0 * C_L0
    c_vx = c_vl * u * wy + c_dm * u * ux + alpha * c_vl * c_vl * ux * abs(ux)
    c_vy = c_vl * u * ux - c_dm * u * wy
    return c_vx, c_vy


@_jitable
def riser_force_coefficient(St: float, m_star: float, C_a: float,
                            added_mass_literal: bool) -> float:
    """Riser fluid-force group ``c_V`` of the dimensionless riser rows.

    Parameters
    ----------
    St, m_star, C_a : float
        Strouhal number, mass ratio ``m_r/m_ar`` (27), added-mass coefficient.
    added_mass_literal : bool
        ``False``: ``m_ar = C_a rho pi d^2 L/4`` (E10) -> ``1/(2 C_a pi^3 St^2 (1+m*))``.
        ``True``: the printed ``m_ar = C_a rho d^2 L/4`` -> ``pi^2`` instead of ``pi^3``.

    Returns
    -------
    float
        ``F_V / (m_rs d_or w_s^2)`` per unit ``C_V`` (derived from (24) in the module
        docstring).
    """
    if added_mass_literal:
        pipow = math.pi * math.pi
    else:
        pipow = math.pi * math.pi * math.pi
    return 1.0 / (2.0 * C_a * pipow * St * St * (1.0 + m_star))


@_jitable
def _wake_acceleration(q, dq, ddxr, ddyr, dxr, eps, kappa, A, wake_velocity):
    """``q''`` from the dimensionless wake oscillator (23)/(32), option E9."""
    if wake_velocity:
        den = 1.0 + dxr * dxr
    else:
        den = 1.0 + ddxr * ddxr
    return -eps * (q * q - 1.0) * dq - q + kappa * ddxr * q / den + A * ddyr


@_jitable
def _pip_core(t, y, p, out, viv, normal_literal, wake_velocity, added_mass_literal, clip):
    """Dimensionless PIP equations (30)-(32) as resolved in MODEL.md section 4."""
    iv = 5
    if viv:
        iv = 6
    xd = y[0]
    yd = y[1]
    psi = y[2]
    xr = y[3]
    yr = y[4]
    dxd = y[iv]
    dyd = y[iv + 1]
    dpsi = y[iv + 2]
    dxr = y[iv + 3]
    dyr = y[iv + 4]

    Omega_ld = p[0]
    Omega_td = p[1]
    Omega_lr = p[2]
    Omega_rb = p[3]
    Omega_0 = p[4]
    zeta_ld = p[5]
    zeta_td = p[6]
    zeta_lr = p[7]
    zeta_lf1 = p[8]
    zeta_lf2 = p[9]
    zeta_rb = p[10]
    mu0 = p[11]
    v_st = p[12]
    e = p[13]
    R_id = p[14]
    R_od = p[15]
    R_0 = p[16]
    eta_m = p[17]

    # contact (13)-(19)
    res = _contact(xd, yd, xr, yr, dxd, dyd, dpsi, dxr, dyr,
                   Omega_rb, zeta_rb, mu0, v_st, R_od, R_0, normal_literal, clip)
    cc = res[2]
    sc = res[3]
    mu = res[6]
    f_n = res[7]
    f_t = mu * f_n
    f_dx = -f_n * cc + f_t * sc
    f_dy = -f_n * sc - f_t * cc

    # drill string: right-hand sides of the three coupled rows
    j = 0.5 * (R_id * R_id + R_od * R_od)
    sp = math.sin(psi)
    cp = math.cos(psi)
    cent = e * dpsi * dpsi
    dmp_d = 2.0 * (zeta_ld + zeta_lf1) * Omega_ld
    cpl_d = 2.0 * zeta_lf1 * Omega_ld
    k_d = Omega_ld * Omega_ld
    r1 = f_dx + cent * cp - dmp_d * dxd + cpl_d * dxr - k_d * xd
    r2 = f_dy + cent * sp - dmp_d * dyd + cpl_d * dyr - k_d * yd
    r3 = (-(R_od / j) * f_t
          - 2.0 * zeta_td * Omega_td * (dpsi - Omega_0)
          - Omega_td * Omega_td * (psi - Omega_0 * t))
    # mass block solved by hand elimination (det = 1), see module docstring
    ddpsi = r3 + (e / j) * (sp * r1 - cp * r2)
    ddxd = r1 + e * sp * ddpsi
    ddyd = r2 - e * cp * ddpsi

    # riser rows
    gx = -eta_m * f_dx
    gy = -eta_m * f_dy
    q = 0.0
    dq = 0.0
    if viv:
        q = y[5]
        dq = y[11]
        cvx, cvy = fluid_coefficients(dxr, dyr, q, p[18], p[19], p[20], p[21])
        c_v = riser_force_coefficient(p[18], p[25], p[26], added_mass_literal)
        gx += c_v * cvx
        gy += c_v * cvy
    dmp_r = 2.0 * (zeta_lr + zeta_lf2) * Omega_lr
    cpl_r = 2.0 * zeta_lf2 * Omega_lr
    k_r = Omega_lr * Omega_lr
    ddxr = gx - dmp_r * dxr + cpl_r * dxd - k_r * xr
    ddyr = gy - dmp_r * dyr + cpl_r * dyd - k_r * yr

    out[0] = dxd
    out[1] = dyd
    out[2] = dpsi
    out[3] = dxr
    out[4] = dyr
    out[iv] = ddxd
    out[iv + 1] = ddyd
    out[iv + 2] = ddpsi
    out[iv + 3] = ddxr
    out[iv + 4] = ddyr
    if viv:
        out[5] = dq
        out[11] = _wake_acceleration(q, dq, ddxr, ddyr, dxr, p[22], p[23], p[24],
                                     wake_velocity)


@_jitable
def _riser_core(t, y, p, out, wake_velocity, added_mass_literal):
    """Single riser with the wake oscillator: riser rows of section 4 without contact."""
    xr = y[0]
    yr = y[1]
    q = y[2]
    dxr = y[3]
    dyr = y[4]
    dq = y[5]
    Omega_lr = p[0]
    zeta_lr = p[1]
    cvx, cvy = fluid_coefficients(dxr, dyr, q, p[2], p[3], p[4], p[5])
    c_v = riser_force_coefficient(p[2], p[9], p[10], added_mass_literal)
    dmp = 2.0 * zeta_lr * Omega_lr
    k = Omega_lr * Omega_lr
    ddxr = c_v * cvx - dmp * dxr - k * xr
    ddyr = c_v * cvy - dmp * dyr - k * yr
    out[0] = dxr
    out[1] = dyr
    out[2] = dq
    out[3] = ddxr
    out[4] = ddyr
    out[5] = _wake_acceleration(q, dq, ddxr, ddyr, dxr, p[6], p[7], p[8], wake_velocity)


# ---------------------------------------------------------------------------
# Public right-hand sides (default options)
# ---------------------------------------------------------------------------
@_jitable
def rhs_pip_viv(t: float, y: NDArray[np.float64], p: NDArray[np.float64],
                out: NDArray[np.float64]) -> None:
    """``dy/dtau`` of the PIP model with VIV (12 states), default options.

    Parameters
    ----------
    t : float
        Dimensionless time ``tau`` (enters through ``Omega_0 tau``, eq. (10)).
    y : ndarray of float64, shape (12,)
        State ordered as ``STATE_NAMES["pip_viv"]``.
    p : ndarray of float64, shape (27,)
        Parameters ordered as ``PARAM_NAMES["pip_viv"]``.
    out : ndarray of float64, shape (12,)
        Receives ``dy/dtau``.
    """
    _pip_core(t, y, p, out, True, False, False, False, False)


@_jitable
def rhs_pip_dry(t: float, y: NDArray[np.float64], p: NDArray[np.float64],
                out: NDArray[np.float64]) -> None:
    """``dy/dtau`` of the PIP model without flow (10 states), default options.

    Parameters
    ----------
    t : float
        Dimensionless time.
    y : ndarray of float64, shape (10,)
        State ordered as ``STATE_NAMES["pip_dry"]``.
    p : ndarray of float64, shape (18,)
        Parameters ordered as ``PARAM_NAMES["pip_dry"]``.
    out : ndarray of float64, shape (10,)
        Receives ``dy/dtau``.
    """
    _pip_core(t, y, p, out, False, False, False, False, False)


@_jitable
def rhs_riser_viv(t: float, y: NDArray[np.float64], p: NDArray[np.float64],
                  out: NDArray[np.float64]) -> None:
    """``dy/dtau`` of a single riser with the wake oscillator (6 states).

    Parameters
    ----------
    t : float
        Dimensionless time (unused, autonomous).
    y : ndarray of float64, shape (6,)
        State ordered as ``STATE_NAMES["riser_viv"]``.
    p : ndarray of float64, shape (11,)
        Parameters ordered as ``PARAM_NAMES["riser_viv"]``.
    out : ndarray of float64, shape (6,)
        Receives ``dy/dtau``.
    """
    _riser_core(t, y, p, out, False, False)


# ---------------------------------------------------------------------------
# Factory with the model options
# ---------------------------------------------------------------------------
def _option_flags(normal: str, wake_denominator: str, added_mass: str,
                  clip_normal_force: bool) -> tuple[bool, bool, bool, bool]:
    if normal not in ("unit", "literal"):
        raise ValueError(f"normal must be 'unit' or 'literal', got {normal!r}")
    if wake_denominator not in ("acceleration", "velocity"):
        raise ValueError(
            f"wake_denominator must be 'acceleration' or 'velocity', got {wake_denominator!r}"
        )
    if added_mass not in ("potential", "literal"):
        raise ValueError(f"added_mass must be 'potential' or 'literal', got {added_mass!r}")
    return (normal == "literal", wake_denominator == "velocity", added_mass == "literal",
            bool(clip_normal_force))


def make_reference(
    variant: str,
    normal: str = "unit",
    wake_denominator: str = "acceleration",
    added_mass: str = "potential",
    clip_normal_force: bool = False,
    jit: bool = False,
) -> Callable[..., None]:
    """Build ``rhs(t, y, p, out)`` for a base variant and the MODEL.md options.

    Parameters
    ----------
    variant : {"pip_viv", "pip_dry", "riser_viv"}
        Base model.  The option variants ``pip_viv_e6`` etc. are ``pip_viv`` with
        one option changed, see :data:`OPTION_VARIANTS`.
    normal : {"unit", "literal"}
        E6: contact normal ``(O_d - O_r)/Gamma`` or, as (16) prints, ``/R_0``.
    wake_denominator : {"acceleration", "velocity"}
        E9: ``1 + x_r''^2`` (from (23)) or ``1 + x_r'^2`` (as (32) prints).
    added_mass : {"potential", "literal"}
        E10: ``pi^3`` or ``pi^2`` in ``c_V``.
    clip_normal_force : bool
        E14: ``f_n = max(f_n, 0)`` during contact.
    jit : bool
        Return ``numba.njit(rhs)`` instead of the plain Python closure.

    Returns
    -------
    callable
        ``rhs(t, y, p, out)`` writing ``dy/dtau`` into ``out``.  Options that do
        not apply to a variant (no contact in ``riser_viv``, no fluid in
        ``pip_dry``) are accepted and ignored.
    """
    nl, wv, al, cl = _option_flags(normal, wake_denominator, added_mass, clip_normal_force)
    if variant == "pip_viv":

        def rhs(t, y, p, out):
            _pip_core(t, y, p, out, True, nl, wv, al, cl)

    elif variant == "pip_dry":

        def rhs(t, y, p, out):
            _pip_core(t, y, p, out, False, nl, False, False, cl)

    elif variant == "riser_viv":

        def rhs(t, y, p, out):
            _riser_core(t, y, p, out, wv, al)

    else:
        raise ValueError(f"unknown variant {variant!r}")
    rhs.__doc__ = (
        f"Reference dy/dtau for {variant} (normal={normal}, wake_denominator="
        f"{wake_denominator}, added_mass={added_mass}, clip_normal_force={clip_normal_force})."
    )
    if jit:
        import numba

        return numba.njit(rhs)
    return rhs


# ---------------------------------------------------------------------------
# Diagnostics for the tests (plain Python)
# ---------------------------------------------------------------------------
def contact_quantities(y: Sequence[float], p: Sequence[float], variant: str = "pip_viv",
                       normal: str = "unit", clip_normal_force: bool = False) -> dict[str, float]:
    """Contact quantities of a PIP state, from the same code as the right-hand side.

    Parameters
    ----------
    y, p : sequence of float
        State and parameters of ``variant`` (``pip_viv`` or ``pip_dry``).
    variant : str
        ``"pip_viv"`` or ``"pip_dry"``.
    normal : {"unit", "literal"}
        E6 option.
    clip_normal_force : bool
        E14 option.

    Returns
    -------
    dict
        ``Gamma, Delta, cos_chi, sin_chi, v_n, v_r, mu, f_n`` (``f_n`` after the
        optional clipping) and ``f_n_raw`` (eq. (14) unclipped, 0 when ``Delta < 0``).
    """
    iv = 6 if variant == "pip_viv" else 5
    nl = normal == "literal"
    args = (y[0], y[1], y[3], y[4], y[iv], y[iv + 1], y[iv + 2], y[iv + 3], y[iv + 4],
            p[3], p[10], p[11], p[12], p[15], p[16], nl)
    g, d, cc, sc, vn, vr, mu, fn = _contact(*args, bool(clip_normal_force))
    raw = _contact(*args, False)[7]
    return {"Gamma": g, "Delta": d, "cos_chi": cc, "sin_chi": sc, "v_n": vn, "v_r": vr,
            "mu": mu, "f_n": fn, "f_n_raw": raw}


def branch_signature(y: Sequence[float], p: Sequence[float], variant: str,
                     normal: str = "unit", clip_normal_force: bool = False) -> tuple[int, ...]:
    """Which smooth branch of the piecewise right-hand side a state lies on.

    Parameters
    ----------
    y, p : sequence of float
        State and parameters of ``variant``.
    variant : str
        ``"pip_viv"``, ``"pip_dry"`` or ``"riser_viv"``.
    normal : {"unit", "literal"}
        E6 option.
    clip_normal_force : bool
        E14 option.

    Returns
    -------
    tuple of int
        ``(contact, stick, sign of mu when sliding, clip active)``; two states with
        the same signature are on the same smooth piece (used to keep finite
        differences away from switching surfaces).  ``riser_viv`` is smooth
        (``u_x |u_x|`` is C1) and always returns ``()``.
    """
    if variant == "riser_viv":
        return ()
    c = contact_quantities(y, p, variant, normal, clip_normal_force)
    contact = int(c["Delta"] >= 0.0)
    if not contact:
        return (0, 0, 0, 0)
    stick = int(abs(c["v_r"]) <= p[12])
    slide_sign = 0 if stick else (1 if c["v_r"] > 0 else -1)
    clip = int(bool(clip_normal_force) and c["f_n_raw"] < 0.0)
    return (1, stick, slide_sign, clip)


# ---------------------------------------------------------------------------
# Random parameter sets and states for the tests
# ---------------------------------------------------------------------------
#: Sampling ranges ``(low, high, log)`` of every dimensionless parameter.  They
#: bracket the paper's values (Tables 1-2 scaled with ``w_s = St w_lr Ur``) with
#: generous margins; ``R_od`` is drawn relative to ``R_id``.
PARAM_RANGES: dict[str, tuple[float, float, bool]] = {
    "Omega_ld": (0.05, 3.0, False),
    "Omega_td": (0.5, 60.0, True),
    "Omega_lr": (0.1, 4.0, False),
    "Omega_rb": (10.0, 2000.0, True),
    "Omega_0": (-8.0, 8.0, False),
    "zeta_ld": (0.0, 0.1, False),
    "zeta_td": (0.0, 1.0, False),
    "zeta_lr": (0.0, 0.05, False),
    "zeta_lf1": (0.0, 0.01, False),
    "zeta_lf2": (0.0, 0.01, False),
    "zeta_rb": (0.01, 0.3, False),
    "mu0": (0.0, 0.5, False),
    "v_st": (1e-4, 1e-2, True),
    "e_star": (0.0, 0.05, False),
    "R_id": (0.1, 0.4, False),
    "R_od": (0.01, 0.2, False),  # added to R_id
    "R_0": (0.02, 0.2, False),
    "eta_m": (0.05, 1.5, False),
    "St": (0.1, 0.3, False),
    "C_L0": (0.1, 0.8, False),
    "C_D0": (0.5, 2.0, False),
    "alpha": (0.0, 3.0, False),
    "eps": (0.01, 0.5, False),
    "kappa": (0.0, 10.0, False),
    "A": (0.0, 30.0, False),
    "m_star": (0.5, 5.0, False),
    "C_a": (0.5, 2.0, False),
}

#: State categories used by :func:`sample_state`.
CATEGORIES = ("free", "slip", "stick", "fn_sign", "band_edge")


def sample_params(rng: np.random.Generator, variant: str) -> NDArray[np.float64]:
    """Draw one parameter vector of ``variant`` from :data:`PARAM_RANGES`.

    Parameters
    ----------
    rng : numpy.random.Generator
        Random generator.
    variant : {"pip_viv", "pip_dry", "riser_viv"}
        Base variant.

    Returns
    -------
    ndarray of float64
        Parameters ordered as ``PARAM_NAMES[variant]``.
    """
    vals: dict[str, float] = {}
    for name in PARAM_NAMES[variant]:
        lo, hi, log = PARAM_RANGES[name]
        if log:
            vals[name] = float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
        else:
            vals[name] = float(rng.uniform(lo, hi))
    if "R_od" in vals:
        vals["R_od"] += vals["R_id"]
    return np.array([vals[n] for n in PARAM_NAMES[variant]], dtype=np.float64)


def sample_state(rng: np.random.Generator, variant: str, p: NDArray[np.float64], category: str,
                 normal: str = "unit") -> tuple[float, NDArray[np.float64]]:
    """Draw a state of ``variant`` aimed at one branch of the contact law.

    Parameters
    ----------
    rng : numpy.random.Generator
        Random generator.
    variant : {"pip_viv", "pip_dry", "riser_viv"}
        Base variant.
    p : ndarray
        Parameters of ``variant`` (needed to place the state relative to ``R_0``,
        ``v_st`` and the ``f_n = 0`` surface).
    category : {"free", "slip", "stick", "fn_sign", "band_edge"}
        ``free``: ``Delta < 0`` (5 % exactly ``Gamma = 0``); ``slip``: contact with
        a random spin; ``stick``: contact with ``|v_r| < 0.95 v_st`` built by
        solving (18) for ``psi'``; ``fn_sign``: contact with ``v_n`` around the
        value where (14) changes sign; ``band_edge``: contact with
        ``|v_r| = v_st (1 +- 0.02)``, across the edge of the stick band.  Contact depths
        are log-uniform in
        ``[1e-6, 0.3] R_0`` (grazing included).  Ignored for ``riser_viv``.
    normal : {"unit", "literal"}
        E6 option, so that the ``stick`` construction uses the kernel's ``chi``.

    Returns
    -------
    t : float
        Time.
    y : ndarray of float64
        State ordered as ``STATE_NAMES[variant]``.
    """
    t = float(rng.uniform(0.0, 50.0))
    if variant == "riser_viv":
        w = 2.0 * math.pi * p[2]
        ux = rng.uniform(-2.0, 3.0)
        y = np.array([rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-3, 3),
                      (1.0 - ux) / w, rng.uniform(-3, 3), rng.uniform(-3, 3)])
        return t, y
    viv = variant == "pip_viv"
    Omega_rb, zeta_rb, v_st, R_od, R_0 = p[3], p[10], p[12], p[15], p[16]
    xr, yr = rng.uniform(-2.0, 2.0, 2)
    th = rng.uniform(0.0, 2.0 * math.pi)
    if category == "free":
        gamma = 0.0 if rng.random() < 0.05 else R_0 * rng.uniform(0.0, 0.999)
        delta = gamma - R_0
    else:
        delta = R_0 * 10.0 ** rng.uniform(-6.0, math.log10(0.3))
        gamma = R_0 + delta
    xd = xr + gamma * math.cos(th)
    yd = yr + gamma * math.sin(th)
    if viv:
        w = 2.0 * math.pi * p[18]
        dxr = (1.0 - rng.uniform(-2.0, 3.0)) / w
    else:
        dxr = rng.uniform(-3.0, 3.0)
    dyr = rng.uniform(-3.0, 3.0)
    vt = rng.uniform(-3.0, 3.0)
    if category == "fn_sign":
        vn = -Omega_rb * max(delta, 0.0) / (2.0 * zeta_rb) * rng.uniform(0.0, 2.0)
        if normal == "literal":
            vn *= R_0 / gamma
    else:
        vn = rng.uniform(-3.0, 3.0)
    dxd = dxr + vn * math.cos(th) - vt * math.sin(th)
    dyd = dyr + vn * math.sin(th) + vt * math.cos(th)
    if category in ("stick", "band_edge"):
        rx, ry = xd - xr, yd - yr
        den = R_0 if normal == "literal" else math.sqrt(rx * rx + ry * ry)
        cc, sc = rx / den, ry / den
        if category == "stick":
            target = v_st * rng.uniform(-0.95, 0.95)
        else:
            target = v_st * rng.choice([-1.0, 1.0]) * (1.0 + rng.uniform(-0.02, 0.02))
        dpsi = (target - (-(dxd - dxr) * sc + (dyd - dyr) * cc)) / R_od
    else:
        dpsi = rng.uniform(-10.0, 10.0)
    psi = rng.uniform(-20.0, 20.0)
    if viv:
        q, dq = rng.uniform(-3.0, 3.0, 2)
        y = [xd, yd, psi, xr, yr, q, dxd, dyd, dpsi, dxr, dyr, dq]
    else:
        y = [xd, yd, psi, xr, yr, dxd, dyd, dpsi, dxr, dyr]
    return t, np.array(y, dtype=np.float64)

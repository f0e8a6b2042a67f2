"""The tangent vectors' share of a step (the numerics: :mod:`pipsym.integrate.tangent`).

* their stages along the state's trial step: :func:`tangent_trial` (the method's own stage
  sums over the n k entries of the tangent block, :func:`pipsym.integrate.methods.combine`,
  and the product J Z per stage: :func:`jacobian_product`, the kernel's fused ``jvp`` or
  ``jac`` and a product that skips J's zeros), or :func:`fused_stages`, the state's and the
  tangent vectors' stages together with one ``rhs_jvp`` call per stage;
* their error estimate's norm, each column measured against its own length
  (:func:`column_norms`, :func:`tangent_error_norm`);
* the maps between steps: the Euler nudge across a located switch, the saltation matrix
  (:func:`saltation`) and the Benettin re-orthonormalization (:func:`orthonormalize`).

The loop that calls them is :mod:`pipsym.integrate.tangent_loop`.
"""

from __future__ import annotations

import math

from .config import jit, jit_hot
from .methods import combine, embedded_error
from .stage_sums import fused_unrolled

__all__ = ["column_norms", "fused_stages", "jacobian_product", "orthonormalize", "saltation",
           "tangent_error_norm", "tangent_trial"]

#: Slots of the tangent loop's small work vector ``trw`` (shared with tangent_loop.py): the
#: step's quadrature of tr J, tr J at the step end, whether the fused stages ran, tr J at the
#: step start, whether ``rhs_jvp`` is used, whether the tangent vectors are in the step-size
#: control, and the state's error norm of the trial.
_QUAD, _TR_END, _READY, _TR0, _STAGES, _CONTROL, _ERR = 0, 1, 2, 3, 4, 5, 6


@jit_hot
def _matmul(J, Z, out):
    """out = J Z (n x n times n x k), skipping the zeros of J; rows of Z in the inner loop."""
    n, k = Z.shape
    for r in range(n):
        for c in range(k):
            out[r, c] = 0.0
        for q in range(n):
            a = J[r, q]
            if a != 0.0:
                for c in range(k):
                    out[r, c] += a * Z[q, c]


@jit_hot
def _trace(J):
    a = 0.0
    for i in range(J.shape[0]):
        a += J[i, i]
    return a


@jit_hot
def jacobian_product(jac, jvp, fused, t, y, p, Z, out, J):
    """out = J(t, y) Z; returns tr J(t, y).

    With the kernel's fused ``jvp`` (``fused`` != 0; generated kernels) J is never formed: the
    product is the sum over each row's structural nonzeros, with the nonzero entries in
    registers. A kernel without it (a hand-written module) evaluates ``jac`` into the
    workspace ``J`` and multiplies, skipping J's zeros."""
    if fused != 0:
        return jvp(t, y, p, Z, out)
    jac(t, y, p, J)
    _matmul(J, Z, out)
    return _trace(J)


@jit_hot
def tangent_trial(jac, jvp, fused, T, t, y, ynew, h, p, K, Y, PhiF, PhinF, Phin, KPF, KP, J,
                  tr0):
    """The tangent vectors' trial step along the state's trial (t, y) -> (t + h, ynew), with
    the state's stage derivatives in ``K`` and its internal stage states in Y[1:s] (as the
    trial left them: methods.explicit_stages) (tangent.py, "the exact derivative of the
    discrete step"): Phin = D(step)(y) Phi.

    On entry ``KP[0]`` = J(t, y) Phi and ``tr0`` = tr J(t, y) (the previous step's end). Fills
    the stage products KP[1 .. s - 1], ``Phin`` and KP[s] = J(t + h, ynew) Phin (the error
    estimate's last stage and the next step's first). ``PhiF``, ``PhinF`` and ``KPF`` are the
    flat (n k) views of Phi, Phin and KP; ``J`` is workspace (:func:`jacobian_product`).
    Returns h sum_i b_i tr J(Y_i), the step's quadrature of the integral of tr J, and
    tr J(t + h, ynew).
    """
    s = T.shape[1] - 1
    tr = h * T[s, 0] * tr0
    tr_end = 0.0
    for i in range(1, s + 1):  # the stages' tangent vectors Z_i, and at i = s Phin
        combine(PhiF, h, T, i, KPF, i, PhinF)
        if i < s:
            tr += h * T[s, i] * jacobian_product(jac, jvp, fused, t + T[s + 2, i] * h, Y[i], p,
                                                 Phin, KP[i], J)
        else:
            tr_end = jacobian_product(jac, jvp, fused, t + h, ynew, p, Phin, KP[s], J)
    return tr, tr_end


@jit_hot
def fused_stages(rhs_jvp, T, t, y, h, p, K, Y, ynew, PhiF, PhinF, Phin, KPF, KP, trw):
    """The state's and the tangent vectors' stages of one explicit trial step in one pass,
    one call of the kernel's ``rhs_jvp`` per stage: f(Y_i) (bit for bit ``rhs``) and
    J(Y_i) Z_i at the same point, sharing the rhs' temporaries. Fills what
    methods.explicit_stages, the rhs at the step end and :func:`tangent_trial` fill (K[1:s + 1],
    Y[1:s], ``ynew``; KP[1:s + 1], ``Phin``), with the same sums in the same order; the
    quadrature of tr J and tr J at the step end go into ``trw`` (from tr J at the step start,
    trw[_TR0]), and trw[_READY] = 1."""
    trw[_READY] = 1.0
    done, trw[_QUAD], trw[_TR_END] = fused_unrolled(rhs_jvp, T, t, y, h, p, K, Y, ynew, PhiF,
                                                    PhinF, Phin, KPF, KP, trw[_TR0])
    if done:  # a built-in method: straight-line (stage_sums.py)
        return
    s = T.shape[1] - 1
    tr = h * T[s, 0] * trw[_TR0]
    for i in range(1, s + 1):  # one site for each sum (the unrolled sums are inlined)
        yi = Y[i] if i < s else ynew
        combine(y, h, T, i, K, i, yi)
        combine(PhiF, h, T, i, KPF, i, PhinF)
        ti = t + T[s + 2, i] * h if i < s else t + h
        tr_i = rhs_jvp(ti, yi, p, Phin, K[i], KP[i])
        if i < s:
            tr += h * T[s, i] * tr_i
        else:
            trw[_TR_END] = tr_i
    trw[_QUAD] = tr


@jit_hot
def column_norms(Phi, scol):
    """scol[c] = |Phi_c|, the length of each tangent vector (kept for the current Phi: the
    error norm's column scale and the orthogonality defect both read it)."""
    n, k = Phi.shape
    for c in range(k):
        a = 0.0
        for r in range(n):
            a += Phi[r, c] * Phi[r, c]
        scol[c] = math.sqrt(a)


@jit_hot
def tangent_error_norm(cfg, T, h, KPF, PhiF, PhinF, atol, errF, e3F, scol):
    """The RMS norm of the tangent vectors' error estimate h sum_j (b_j - b_hat_j) KP_j over
    the n k entries, in units of atol_r |Phi_c| + rtol max(|Phi_rc|, |Phin_rc|): each column is
    measured relative to its own length at the step start (``scol``: :func:`column_norms`;
    unit after a renormalization), so a growing or decaying vector is controlled like a unit
    one. The estimate is the state's (methods.embedded_error: for DOP853 its mixed err5/err3
    combination, entry by entry, with ``e3F`` as its workspace)."""
    embedded_error(T, h, KPF, errF, e3F)
    n = atol.shape[0]
    k = scol.shape[0]
    acc = 0.0
    for r in range(n):
        for c in range(k):
            i = r * k + c
            e = errF[i] / (atol[r] * scol[c] + cfg.rtol * max(abs(PhiF[i]), abs(PhinF[i])))
            acc += e * e
    return math.sqrt(acc / (n * k))


@jit
def _euler_tangent(JPhi, d, Phi):
    """Phi <- (I + d J) Phi (the nudge), from ``JPhi`` = J Phi."""
    n, k = Phi.shape
    for r in range(n):
        for c in range(k):
            Phi[r, c] += d * JPhi[r, c]


@jit
def saltation(Phi, f_minus, f_plus, grad_g, g_t, ts):
    """Phi <- S Phi, S = I + (f+ - f-) grad_g^T / (grad_g . f- + dg/dt); accumulates
    log|det S|. A grazing (zero denominator) is counted and not applied."""
    n, k = Phi.shape
    den = g_t
    num = g_t
    for i in range(n):
        den += grad_g[i] * f_minus[i]
        num += grad_g[i] * f_plus[i]
    if den == 0.0 or not math.isfinite(num / den):
        ts.n_grazing += 1
        return
    for c in range(k):
        a = 0.0
        for i in range(n):
            a += grad_g[i] * Phi[i, c]
        a /= den
        for r in range(n):
            Phi[r, c] += (f_plus[r] - f_minus[r]) * a
    ts.log_det_saltation += math.log(abs(num / den))
    ts.n_saltations += 1


@jit
def orthonormalize(Phi, logr):
    """Modified Gram-Schmidt, twice, on the columns of Phi in place; logr[j] = log R_jj."""
    n, k = Phi.shape
    for j in range(k):
        for _rep in range(2):
            for i in range(j):
                r = 0.0
                for q in range(n):
                    r += Phi[q, i] * Phi[q, j]
                for q in range(n):
                    Phi[q, j] -= r * Phi[q, i]
        nrm = 0.0
        for q in range(n):
            nrm += Phi[q, j] * Phi[q, j]
        nrm = math.sqrt(nrm)
        logr[j] = math.log(nrm) if nrm > 0.0 else -math.inf
        if nrm > 0.0:
            for q in range(n):
                Phi[q, j] /= nrm

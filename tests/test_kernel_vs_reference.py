"""Generated kernels (``pipsym.generated.*``) against the hand-written oracle.

For every variant the SymPy-generated ``rhs`` is compared with
``tests/reference_model.py`` (an independent transcription of MODEL.md section 4,
itself checked against the paper's dimensional equations (4)-(26) in
``test_reference_model.py``) at 1500 seeded random states and parameter sets
per variant.  The states are built to cover every branch: free flight
(``Delta < 0``, including ``Gamma = 0`` exactly), contact from grazing
(``Delta = 1e-6 R_0``) to deep (``0.3 R_0``), stick (``|v_r| < v_st``, built by
solving (18) for ``psi'``), the edge of the stick band (``|v_r| = v_st (1 +- 2 %)``)
and slip of both signs, both signs of ``v_n`` and of
``f_n`` (the E14 clip), of ``u_x``, ``q``, ``y_r'``; coverage is asserted, not
assumed.

Error measure.  Per sample and component ``i``::

    err_i = |g_i - r_i| / max(1, |g_i|, |r_i|, 16 eps kappa_i / 1e-12)

and ``max err_i <= 1e-12`` is required.  ``max(1, |g|, |r|)`` is the usual
mixed absolute/relative measure (absolute 1e-12 for components below 1).
``kappa_i = sum_k |df_i/dx_k| |x_k|`` over all inputs ``x`` (states, parameters,
``tau``) is the first-order condition magnitude of the component, estimated
from the reference by central differences; ``16 eps kappa_i`` is the error that
rounding the inputs (or an intermediate such as ``Gamma``) by ~16 ulp can
cause.  It matters only where the model itself is ill-conditioned -- e.g.
``Omega_rb^2 (Gamma - R_0)`` at grazing contact, where one ulp of ``Gamma`` is
amplified by ``Omega_rb^2 ~ 4e6`` while ``f_n`` is small -- and is there far below
any transcription error, which would be of the order of a whole term.

The Jacobians are checked against central differences of the generated ``rhs``
at states whose finite-difference stencil stays on one smooth branch (same
contact / stick / slide-sign / clip state, per the reference), with the
per-column best of several step sizes and a tolerance of 1e-6 relative to the
row's largest entry, after subtracting the difference quotient's rounding noise
``8 eps kappa_i / h`` (large where a row holds big cancelling terms such as
``Omega_td^2 (psi - Omega_0 tau)``; near a stick-band edge only small steps are
usable).  ``jac`` writes only the structurally nonzero entries into a zeroed
``out``; ``test_jac_sparsity_is_fixed`` checks that this set does not depend on
the state and that every entry it skips is identically zero.
"""

from __future__ import annotations

import importlib
import importlib.util
from types import ModuleType

import numba
import numpy as np
import pytest
import reference_model as rm

pytest.importorskip("pipsym.generated", reason="pipsym is not installed (pip install -e .)")

REQUIRED = ["pip_viv", "pip_dry", "riser_viv",
            "pip_viv_e6", "pip_viv_e9", "pip_viv_e10", "pip_viv_e14"]
# further option variants are tested when the generator provides them
OPTIONAL = [v for v in rm.OPTION_VARIANTS if v not in REQUIRED
            and importlib.util.find_spec(f"pipsym.generated.{v}") is not None]
N_SAMPLES = 1500
N_JAC_SAMPLES = 300
TOL = 1e-12
EPS = float(np.finfo(np.float64).eps)
KAPPA_ULPS = 16.0


def _load(name: str) -> ModuleType:
    return importlib.import_module(f"pipsym.generated.{name}")


_REF_CACHE: dict[str, object] = {}


def _reference(name: str):
    if name not in _REF_CACHE:
        base, opts = rm.OPTION_VARIANTS[name]
        _REF_CACHE[name] = rm.make_reference(base, jit=True, **opts)
    return _REF_CACHE[name]


@numba.njit(cache=False)
def _kappa(rhs, t, y, p, h, kappa):  # pragma: no cover - jitted
    """kappa_i = sum_k |f_i(x + h|x_k|) - f_i(x - h|x_k|)| / (2h) over y, p and t."""
    n = y.size
    fp = np.empty(n)
    fm = np.empty(n)
    for i in range(n):
        kappa[i] = 0.0
    for k in range(n):
        v = y[k]
        if v != 0.0:
            y[k] = v + h * abs(v)
            rhs(t, y, p, fp)
            y[k] = v - h * abs(v)
            rhs(t, y, p, fm)
            y[k] = v
            for i in range(n):
                kappa[i] += abs(fp[i] - fm[i]) / (2.0 * h)
    for k in range(p.size):
        v = p[k]
        if v != 0.0:
            p[k] = v + h * abs(v)
            rhs(t, y, p, fp)
            p[k] = v - h * abs(v)
            rhs(t, y, p, fm)
            p[k] = v
            for i in range(n):
                kappa[i] += abs(fp[i] - fm[i]) / (2.0 * h)
    if t != 0.0:
        rhs(t + h * abs(t), y, p, fp)
        rhs(t - h * abs(t), y, p, fm)
        for i in range(n):
            kappa[i] += abs(fp[i] - fm[i]) / (2.0 * h)


def _samples(name: str, n: int, seed: int):
    """Seeded (t, y, p) triples cycling through the state categories."""
    base, opts = rm.OPTION_VARIANTS[name]
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        p = rm.sample_params(rng, base)
        t, y = rm.sample_state(rng, base, p, rm.CATEGORIES[i % len(rm.CATEGORIES)],
                               str(opts["normal"]))
        out.append((t, y, p))
    return out


def _coverage(name: str, samples) -> dict[str, int]:
    base, opts = rm.OPTION_VARIANTS[name]
    cov: dict[str, int] = {}

    def bump(key: str, cond: bool) -> None:
        cov[key] = cov.get(key, 0) + int(bool(cond))

    for _, y, p in samples:
        if base == "riser_viv":
            ux = 1.0 - 2.0 * np.pi * p[2] * y[3]
            bump("u_x<0", ux < 0)
            bump("u_x>0", ux > 0)
            bump("q<0", y[2] < 0)
            bump("q>0", y[2] > 0)
            bump("dy_r<0", y[4] < 0)
            bump("dy_r>0", y[4] > 0)
            continue
        c = rm.contact_quantities(y, p, base, str(opts["normal"]),
                                  bool(opts["clip_normal_force"]))
        contact = c["Delta"] >= 0
        vst = p[12]
        bump("free", not contact)
        bump("Gamma=0", c["Gamma"] == 0.0)
        bump("contact", contact)
        bump("grazing", contact and c["Delta"] < 1e-4 * p[16])
        bump("stick v_r>0", contact and 0 < c["v_r"] <= vst)
        bump("stick v_r<0", contact and -vst <= c["v_r"] < 0)
        bump("slip v_r>0", contact and c["v_r"] > vst)
        bump("slip v_r<0", contact and c["v_r"] < -vst)
        bump("|v_r|~v_st", contact and abs(abs(c["v_r"]) - vst) < 0.02 * vst)
        bump("v_n>0", contact and c["v_n"] > 0)
        bump("v_n<0", contact and c["v_n"] < 0)
        bump("f_n_raw>0", contact and c["f_n_raw"] > 0)
        bump("f_n_raw<0", contact and c["f_n_raw"] < 0)
        if base == "pip_viv":
            ux = 1.0 - 2.0 * np.pi * p[18] * y[9]
            bump("u_x<0", ux < 0)
            bump("u_x>0", ux > 0)
            bump("q<0", y[5] < 0)
            bump("q>0", y[5] > 0)
            bump("dy_r<0", y[10] < 0)
            bump("dy_r>0", y[10] > 0)
    return cov


MIN_COVERAGE = {
    "free": 200, "Gamma=0": 5, "contact": 600, "grazing": 30,
    "stick v_r>0": 100, "stick v_r<0": 100, "slip v_r>0": 150, "slip v_r<0": 150,
    "|v_r|~v_st": 200,
    "v_n>0": 200, "v_n<0": 200, "f_n_raw>0": 200, "f_n_raw<0": 50,
    "u_x<0": 200, "u_x>0": 200, "q<0": 200, "q>0": 200, "dy_r<0": 200, "dy_r>0": 200,
}


# ---------------------------------------------------------------------------
# metadata
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", REQUIRED + OPTIONAL)
def test_names_and_options(name: str) -> None:
    mod = _load(name)
    base, opts = rm.OPTION_VARIANTS[name]
    assert tuple(mod.STATE_NAMES) == rm.STATE_NAMES[base]
    assert tuple(mod.PARAM_NAMES) == rm.PARAM_NAMES[base]
    assert mod.N_STATES == len(rm.STATE_NAMES[base])
    assert mod.N_PARAMS == len(rm.PARAM_NAMES[base])
    assert {k: mod.OPTIONS[k] for k in rm.DEFAULT_OPTIONS} == opts


# ---------------------------------------------------------------------------
# rhs
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", REQUIRED + OPTIONAL)
def test_rhs_matches_reference(name: str) -> None:
    mod = _load(name)
    ref = _reference(name)
    base, _ = rm.OPTION_VARIANTS[name]
    samples = _samples(name, N_SAMPLES, seed=20240527 + len(name))

    cov = _coverage(name, samples)
    missing = {k: cov[k] for k in cov if cov[k] < MIN_COVERAGE[k]}
    assert not missing, f"sampling does not cover {missing} (of {len(samples)})"

    n = len(rm.STATE_NAMES[base])
    g = np.empty(n)
    r = np.empty(n)
    kap = np.empty(n)
    worst, worst_plain, where = 0.0, 0.0, None
    for idx, (t, y, p) in enumerate(samples):
        mod.rhs(t, y.copy(), p.copy(), g)
        ref(t, y, p, r)
        assert np.all(np.isfinite(g)), (idx, t, y, p, g)
        _kappa(ref, t, y.copy(), p.copy(), 1e-10, kap)
        diff = np.abs(g - r)
        mixed = np.maximum(1.0, np.maximum(np.abs(g), np.abs(r)))
        scale = np.maximum(mixed, KAPPA_ULPS * EPS / TOL * kap)
        err = diff / scale
        k = int(np.argmax(err))
        if err[k] > worst:
            worst, where = float(err[k]), (idx, k, float(g[k]), float(r[k]), float(kap[k]))
        worst_plain = max(worst_plain, float(np.max(diff / mixed)))
    assert worst <= TOL, (
        f"{name}: max error {worst:.3g} at (sample, component, gen, ref, kappa)={where}; "
        f"without the conditioning allowance {worst_plain:.3g}"
    )


@pytest.mark.parametrize("name", [v for v in REQUIRED + OPTIONAL
                                  if rm.OPTION_VARIANTS[v][0] != "riser_viv"])
def test_contact_edge_cases(name: str) -> None:
    """Gamma = 0 exactly (no force, no NaN) and Delta = 0 exactly (H(0) = 1)."""
    mod = _load(name)
    ref = _reference(name)
    base, opts = rm.OPTION_VARIANTS[name]
    rng = np.random.default_rng(7)
    n = len(rm.STATE_NAMES[base])
    iv = 6 if base == "pip_viv" else 5
    g = np.empty(n)
    r = np.empty(n)
    for _ in range(50):
        p = rm.sample_params(rng, base)
        t, y = rm.sample_state(rng, base, p, "slip")
        y[0], y[1] = y[3], y[4]  # Gamma = 0
        mod.rhs(t, y, p, g)
        ref(t, y, p, r)
        assert np.all(np.isfinite(g))
        np.testing.assert_allclose(g, r, rtol=TOL, atol=TOL)
        y[3] = y[4] = 0.0
        y[0], y[1] = p[16], 0.0  # Gamma == R_0 exactly: Delta = 0
        assert rm.contact_quantities(y, p, base, str(opts["normal"]))["Delta"] == 0.0
        y[iv] = abs(y[iv]) + 0.1  # v_n > 0 so that (14) is nonzero at Delta = 0
        mod.rhs(t, y, p, g)
        ref(t, y, p, r)
        scale = np.maximum(1.0, np.abs(r))
        assert np.all(np.abs(g - r) <= TOL * scale), (
            "H(0) convention differs (MODEL/paper: H = 1 for Delta >= 0)", g - r)


# ---------------------------------------------------------------------------
# jac
# ---------------------------------------------------------------------------
JAC_STEPS = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
JAC_TOL = 1e-6


@pytest.mark.parametrize("name", REQUIRED + OPTIONAL)
def test_jac_matches_finite_differences(name: str) -> None:
    mod = _load(name)
    ref = _reference(name)
    base, opts = rm.OPTION_VARIANTS[name]
    normal, clip = str(opts["normal"]), bool(opts["clip_normal_force"])
    n = len(rm.STATE_NAMES[base])
    samples = _samples(name, N_JAC_SAMPLES, seed=99 + len(name))
    J = np.empty((n, n))
    kap = np.empty(n)
    fp = np.empty(n)
    fm = np.empty(n)
    checked = 0
    kinds: dict[tuple[int, ...], int] = {}
    for idx, (t, y, p) in enumerate(samples):
        sig = rm.branch_signature(y, p, base, normal, clip)
        J[:] = 0.0  # completeness of the write is test_jac_writes_every_entry's business
        mod.jac(t, y.copy(), p.copy(), J)
        assert np.all(np.isfinite(J)), (idx, J)
        row_scale = np.maximum(1.0, np.max(np.abs(J), axis=1))
        _kappa(ref, t, y.copy(), p.copy(), 1e-10, kap)  # size of the terms of each row
        ok_sample = True
        for k in range(n):
            best = np.inf
            best_row = np.full(n, np.inf)
            for hrel in JAC_STEPS:
                h = hrel * max(1.0, abs(y[k]))
                yp, ym = y.copy(), y.copy()
                yp[k] += h
                ym[k] -= h
                if (rm.branch_signature(yp, p, base, normal, clip) != sig
                        or rm.branch_signature(ym, p, base, normal, clip) != sig):
                    continue  # stencil crosses a switching surface
                mod.rhs(t, yp, p, fp)
                mod.rhs(t, ym, p, fm)
                col = (fp - fm) / (2.0 * h)
                # minus the rounding noise of the difference quotient, ~eps * terms / h
                rel = np.maximum(np.abs(col - J[:, k]) - 8.0 * EPS * kap / h, 0.0) / row_scale
                if np.max(rel) < best:
                    best, best_row = float(np.max(rel)), rel
            if not np.isfinite(best):
                ok_sample = False  # too close to a switching surface: skip sample
                break
            bad = [f"d({rm.STATE_NAMES[base][i]})'/d{rm.STATE_NAMES[base][k]}: "
                   f"{best_row[i]:.3g}" for i in range(n) if best_row[i] > JAC_TOL]
            assert not bad, f"{name} jac differs from FD (sample {idx}): {bad}"
        if ok_sample:
            checked += 1
            kinds[sig] = kinds.get(sig, 0) + 1
    assert checked >= 0.8 * N_JAC_SAMPLES, checked
    if base != "riser_viv":
        # free flight, stick and slip both signs all checked
        assert kinds.get((0, 0, 0, 0), 0) >= 20, kinds
        assert sum(v for s, v in kinds.items() if s[:2] == (1, 1)) >= 20, kinds
        assert sum(v for s, v in kinds.items() if s[:3] == (1, 0, 1)) >= 20, kinds
        assert sum(v for s, v in kinds.items() if s[:3] == (1, 0, -1)) >= 20, kinds


@pytest.mark.parametrize("name", REQUIRED + OPTIONAL)
def test_jac_sparsity_is_fixed(name: str) -> None:
    """``jac`` writes the same entries at every state, and only those can be nonzero.

    The generated ``jac`` writes only the structurally nonzero entries and relies on
    a zeroed ``out`` (``pipsym.kernels.Kernel.eval_jac`` passes ``np.zeros``).
    That is safe for a buffer zeroed once and reused only if the written set does
    not depend on the state (free flight / contact / stick / slip), and if every
    entry it leaves alone is identically zero -- checked here against central
    differences of the reference.
    """
    mod = _load(name)
    ref = _reference(name)
    base, _ = rm.OPTION_VARIANTS[name]
    n = len(rm.STATE_NAMES[base])
    J = np.empty((n, n))
    written = None
    fp = np.empty(n)
    fm = np.empty(n)
    for t, y, p in _samples(name, 40, seed=5):
        J[:] = np.nan
        mod.jac(t, y, p, J)
        mask = np.isfinite(J)
        if written is None:
            written = mask
        assert np.array_equal(mask, written), f"{name}.jac writes a state-dependent set"
        for k in range(n):
            h = 1e-7 * max(1.0, abs(y[k]))
            yp, ym = y.copy(), y.copy()
            yp[k] += h
            ym[k] -= h
            ref(t, yp, p, fp)
            ref(t, ym, p, fm)
            leaked = [rm.STATE_NAMES[base][i] for i in range(n)
                      if not mask[i, k] and fp[i] != fm[i]]
            assert not leaked, (f"{name}.jac leaves d({leaked})'/d{rm.STATE_NAMES[base][k]} "
                                "unwritten but it is not zero")

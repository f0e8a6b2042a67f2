"""The emitted ``jac_dt`` (derive/emit.py, ``_jac_dt_body``): J = df/dy and f_t = df/dt at
fixed y in one pass, for the Rosenbrock methods (pipsym/integrate/rosenbrock.py).

References: central differences of the kernel's ``rhs`` in t (f_t), the kernel's own ``jac``
(J; itself checked against central differences of rhs in tests/test_kernel_vs_reference.py,
printed here through a CSE of its own), and for the Rosenbrock path the forward difference of
f_t the integrator falls back to for kernels without ``HAS_JAC_DT``. The PIP states cover free
flight, contact with slip of both signs, stick and the stick band's edge (the reference
model's sampler, with coverage asserted); the example models (a user model: the Jeffcott
rotor with rub, the forced Duffing and the van der Pol oscillator, and the first-order Lorenz
system) and the forced linear test model at random states.
"""

from __future__ import annotations

import types
from pathlib import Path

import numpy as np
import pytest
import reference_model as rm

from pipsym.integrate import integrate
from pipsym.kernels import load

_ROOT = Path(__file__).resolve().parents[1]
PIP = ["pip_viv", "pip_dry", "riser_viv"]
OTHERS = [str(_ROOT / "examples/generated" / f"{m}.py")
          for m in ("jeffcott_rub", "duffing", "van_der_pol", "lorenz")]
OTHERS.append(str(_ROOT / "tests/models/generated/forced_linear.py"))


def _states(kernel: str, n_samples: int, seed: int):
    """(t, y, p) triples: the PIP sampler's categories in turn, or uniform random states."""
    rng = np.random.default_rng(seed)
    m = load(kernel).module
    for i in range(n_samples):
        if kernel in PIP:
            p = rm.sample_params(rng, kernel)
            t, y = rm.sample_state(rng, kernel, p, rm.CATEGORIES[i % len(rm.CATEGORIES)])
        else:
            p = rng.uniform(0.2, 1.5, m.N_PARAMS)
            t, y = float(rng.uniform(0.0, 20.0)), rng.uniform(-1.5, 1.5, m.N_STATES)
        yield float(t), np.asarray(y, dtype=float), np.asarray(p, dtype=float)


@pytest.mark.parametrize("kernel", PIP + OTHERS)
def test_jac_dt_is_the_jacobian_and_the_time_derivative(kernel):
    """Rows 0..n-1 of jac_dt are jac (the same entries written, values to rounding), row n is
    the central difference of rhs in t; entries it leaves unwritten are exactly zero (jac's
    structural zeros, and f_t components whose difference in t vanishes identically)."""
    m = load(kernel).module
    n = m.N_STATES
    assert m.HAS_JAC_DT and m.SECOND_ORDER_HALF == (0 if "lorenz" in kernel else n // 2)
    out = np.empty((n + 1, n))
    J = np.empty((n, n))
    fp, fm, f0 = np.empty(n), np.empty(n), np.empty(n)
    checked_ft = 0
    for t, y, p in _states(kernel, 60, seed=17):
        out[:] = np.nan
        J[:] = np.nan
        m.jac_dt(t, y, p, out)
        m.jac(t, y, p, J)
        written = np.isfinite(out)
        assert np.all(np.isfinite(J)) and np.all(J[~written[:n]] == 0.0)
        half = m.SECOND_ORDER_HALF  # the Rosenbrock step's Schur path trusts it (no check)
        if half:
            assert np.array_equal(J[:half], np.hstack([np.zeros((half, half)), np.eye(half)]))
        scale = np.maximum(1.0, np.abs(J).max(axis=1, keepdims=True))
        np.testing.assert_allclose(np.where(written[:n], out[:n], 0.0) / scale, J / scale,
                                   rtol=0, atol=1e-12)
        h = 1e-5 * max(1.0, abs(t))
        m.rhs(t + h, y, p, fp)
        m.rhs(t - h, y, p, fm)
        m.rhs(t, y, p, f0)
        fd = (fp - fm) / (2.0 * h)
        ft = np.where(written[n], out[n], 0.0)
        assert np.all(fp[~written[n]] == fm[~written[n]]), "an unwritten f_t entry is not zero"
        noise = 1e-15 * np.maximum(1.0, np.abs(f0)) / h  # rounding of the difference quotient
        tol = 1e-7 * np.maximum(1.0, np.abs(ft)) + 8.0 * noise
        assert np.all(np.abs(ft - fd) <= tol), (kernel, t, ft, fd)
        checked_ft += int(np.any(ft != 0.0))
    if kernel != "riser_viv" and not kernel.endswith(("van_der_pol.py", "lorenz.py")):
        assert checked_ft >= 40  # the drive makes these kernels non-autonomous


def test_pip_states_cover_free_flight_stick_and_slip():
    """The samples of the test above reach every branch of the contact and friction law."""
    kinds = set()
    for _t, y, p in _states("pip_viv", 60, seed=17):
        kinds.add(rm.branch_signature(y, p, "pip_viv")[:3])
    assert (0, 0, 0) in kinds  # free flight
    assert any(k[:2] == (1, 1) for k in kinds)  # stick
    assert (1, 0, 1) in kinds and (1, 0, -1) in kinds  # slip, both signs


def _without_jac_dt(kernel):
    """The kernel module without jac_dt and HAS_JAC_DT: a hand-written kernel's contract."""
    m = load(kernel).module
    mod = types.ModuleType(f"{m.__name__}_no_jac_dt")
    for name in dir(m):
        if not name.startswith("_") and name not in ("jac_dt", "HAS_JAC_DT"):
            setattr(mod, name, getattr(m, name))
    return mod


@pytest.mark.parametrize("method", ["rodas5p", "rodas4"])
def test_rosenbrock_takes_f_t_from_jac_dt(method):
    """A Rosenbrock run of the PIP kernel in stick-slip (Fig. 10 case, on its attractor) with
    jac_dt saves the one rhs call per step of the forward difference of f_t, and agrees with
    the run that forms f_t by that difference (the kernel without jac_dt) to the difference's
    own error."""
    from pipsym.pip.tables import paper_groups

    k = load("pip_viv")
    p = np.asarray(paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=3.64).to_array(), float)
    y0 = np.zeros(k.n_states)
    y0[0] = 0.01
    kw = dict(method=method, adaptive=False, dt=2e-3, events=False, outputs=False)
    a = integrate(k, y0, p, (0.0, 3.0), **kw)
    b = integrate(_without_jac_dt("pip_viv"), y0, p, (0.0, 3.0), **kw)
    assert a.status == b.status == 0 and a.n_steps == b.n_steps
    assert b.n_rhs - a.n_rhs == a.n_steps  # J (and f_t) fresh at every step
    scale = np.maximum(1.0, np.abs(np.asarray(a.y_final)))
    assert np.abs(np.asarray(a.y_final) - np.asarray(b.y_final)).max() / scale.max() < 1e-7

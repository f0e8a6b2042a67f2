"""The C anchor of the speed benchmarks (benchmarks/c_anchor.py) computes what the kernel does.

The anchor prints the generated rhs' CSE'd SymPy expressions with SymPy's C printer and runs
them in the same RK4 loop as the numba benchmark loop (benchmarks/loops.py), built with
``gcc -O3`` without fast-math. The two must agree to rounding over many steps -- from free flight
through contact onset into rubbing with stick and slip, where every branch of the contact law is
taken -- on the Fig. 9 case (pip_viv, Ur = 6, mu0 = 0.2, 1.04 Omega_ld) and at Ur = 0
(pip_dry). The runtime's own RK4 (``pipsym.integrate.integrate``) is an independent second
implementation of the loop: it must agree with the anchor to the rounding level of a
differently ordered sum over the same steps before the first impact.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="the C anchor needs gcc")

N_STEPS = {"fig9": 60_000, "dry": 60_000}  # tau = 120 and 60: free flight into contact


@pytest.fixture(scope="module", params=["fig9", "dry"])
def case(request):
    from benchmarks.c_anchor import load_anchor
    from benchmarks.common import case_inputs

    variant, p, y0, dt = case_inputs(request.param)
    return request.param, variant, load_anchor(variant), p, y0, dt


def _contact_fraction(kernel_module, p, y0, dt, n):
    from benchmarks.loops import rk4_trajectory

    _, ys = rk4_trajectory(kernel_module.rhs, 0.0, y0, p, dt, n, 50)
    out = np.empty(kernel_module.N_OUTPUTS)
    k = kernel_module.OUTPUT_NAMES.index("contact")
    flags = []
    for y in ys:
        kernel_module.outputs(0.0, y, p, out)
        flags.append(out[k])
    return float(np.mean(flags))


def test_rhs_agrees_with_kernel(case):
    import importlib

    name, variant, anchor, p, y0, dt = case
    module = importlib.import_module(f"pipsym.generated.{variant}")
    rng = np.random.default_rng(12)
    out = np.empty(module.N_STATES)
    for _ in range(200):
        # States around contact (Gamma ~ R_0) and with both signs of the slip velocity.
        y = y0 + rng.normal(scale=0.05, size=y0.size)
        module.rhs(0.3, y, p, out)
        np.testing.assert_allclose(anchor.rhs(0.3, y, p), out, rtol=1e-14, atol=1e-14)


def test_rk4_agrees_over_many_steps(case):
    import importlib

    from benchmarks.loops import rk4_loop

    name, variant, anchor, p, y0, dt = case
    module = importlib.import_module(f"pipsym.generated.{variant}")
    n = N_STEPS[name]
    # The run crosses contact onset and settles into rubbing: every branch is exercised.
    assert 0.2 < _contact_fraction(module, p, y0, dt, n) < 1.0
    y_c = anchor.rk4(y0, p, 0.0, dt, n)
    y_nb = rk4_loop(module.rhs, 0.0, y0, p, dt, n)
    scale = np.maximum(np.abs(y_nb), 1e-3)
    assert np.max(np.abs(y_c - y_nb) / scale) < 1e-12


def test_rk4_agrees_with_runtime_integrator(case):
    import importlib

    from pipsym.integrate import integrate

    name, variant, anchor, p, y0, dt = case
    module = importlib.import_module(f"pipsym.generated.{variant}")
    # Rounding differences are amplified at impacts (about 1e-15 at tau = 2, 1e-7 at tau = 10
    # on Fig. 9): compare before the first contact.
    n = 1_000
    raw = integrate(module, y0, p, (0.0, n * dt), method="rk4", dt=dt, outputs=False)
    y_rt = np.asarray(raw.y_final)
    y_c = anchor.rk4(y0, p, 0.0, dt, n)
    assert np.max(np.abs(y_c - y_rt)) < 1e-12 * max(1.0, np.max(np.abs(y_c)))

"""The 0-1 test for chaos (pipsym.dynamics.zero_one): chaotic and regular references."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from pipsym.dynamics.zero_one import (
    _displacement,
    autocorrelation_spacing,
    zero_one_flow,
    zero_one_test,
)
from pipsym.integrate import integrate
from pipsym.kernels import load

sys.path.insert(0, str(Path(__file__).parent))
from toy_kernels import lorenz  # noqa: E402


def _logistic(r: float, n: int, x0: float = 0.3, skip: int = 500) -> np.ndarray:
    x = np.empty(n + skip)
    x[0] = x0
    for i in range(1, x.size):
        x[i] = r * x[i - 1] * (1.0 - x[i - 1])
    return x[skip:]


def test_displacement_matches_the_direct_sum():
    """The FFT form of M_c(n) equals the definition (a mean over j of |z(j+n) - z(j)|^2)."""
    x = _logistic(4.0, 1500)
    c = np.array([0.8, 1.9])
    M = _displacement(x, c, 150)
    j = np.arange(1, x.size + 1)
    for row, cc in zip(M, c, strict=True):
        p, q = np.cumsum(x * np.cos(j * cc)), np.cumsum(x * np.sin(j * cc))
        direct = [np.mean((p[n:] - p[:-n]) ** 2 + (q[n:] - q[:-n]) ** 2) for n in range(1, 151)]
        np.testing.assert_allclose(row, direct, rtol=1e-9)


def test_logistic_map_chaotic_and_periodic():
    assert zero_one_test(_logistic(4.0, 2000)).K > 0.95
    assert zero_one_test(_logistic(3.9, 2000)).K > 0.9  # chaotic (lambda ~ 0.49)
    assert abs(zero_one_test(_logistic(3.55, 2000)).K) < 0.1  # period 8
    assert abs(zero_one_test(_logistic(3.83, 2000)).K) < 0.1  # period-3 window


def test_quasi_periodic_and_constant_signals_are_regular():
    t = np.arange(3000.0)
    quasi = np.cos(t) + 0.5 * np.cos(math.sqrt(2.0) * t)
    assert abs(zero_one_test(quasi).K) < 0.1
    assert zero_one_test(np.full(300, 2.5)).K == 0.0


def test_lorenz_flow_sampled_at_the_autocorrelation_minimum():
    """K ~ 1 for the Lorenz flow when subsampled; the raw fine sampling is flagged."""
    k = load(lorenz)
    r = integrate(k, [1.0, 1.0, 20.0], [10.0, 28.0, 8.0 / 3.0], (0.0, 320.0), method="rk4",
                  dt=0.01, dt_out=0.05, t_transient=20.0, outputs=False)
    x = r.y[:, 0]
    assert autocorrelation_spacing(x) > 3
    res = zero_one_flow(r.t, x)
    assert res.K > 0.8
    fine = zero_one_test(x[:3000])
    assert fine.oversampled and fine.K < 0.8  # oversampling breaks the test


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="at least 100"):
        zero_one_test(np.arange(50.0))
    with pytest.raises(ValueError, match="non-finite"):
        zero_one_test(np.r_[np.arange(200.0), np.nan])
    with pytest.raises(ValueError, match="c_range"):
        zero_one_test(np.arange(200.0), c_range=(0.0, 4.0))
    with pytest.raises(ValueError, match="n_cut"):
        zero_one_test(np.arange(200.0), n_cut=150)


def test_chaos_reductions_in_a_sweep():
    """RunConfig(chaos=...): per-point lambda_1, lambda_2 and K on the Lorenz system: chaotic at
    rho = 28 (lambda_1 = 0.9056, K ~ 1), a stable periodic orbit at rho = 160 (lambda_1 = 0,
    lambda_2 < 0, K ~ 0)."""
    from pipsym.sweep import RunConfig, continuation, run_sweep

    chaos = {"lyapunov": 2, "zero_one": "x", "zero_one_spacing": 0.25, "renorm_dt": 0.5}
    s = continuation(lorenz.__file__, "rho", [28.0, 160.0], directions=("up",),
                     run=RunConfig(transient=20, window=120, method="rk4", dt=0.005,
                                   samples_per_period=8, chaos=chaos))
    ds = run_sweep(s, n_workers=1, progress=False).squeeze()
    lam = ds["lyapunov"].values
    assert list(ds["exponent"].values) == [1, 2] and np.all(ds["status"].values == 0)
    assert abs(lam[0, 0] - 0.9056) < 0.15 and abs(lam[1, 0]) < 0.05 and lam[1, 1] < -0.5
    K = ds["zero_one_K"].values
    assert K[0] > 0.9 and abs(K[1]) < 0.2
    assert np.all(np.isnan(ds["lyapunov_stability"].values))  # DOPRI5: no fixed-step guard


def test_bad_chaos_configuration_is_named():
    from pipsym.sweep import RunConfig
    from pipsym.validation import ParameterError

    with pytest.raises(ParameterError, match="lyapunov"):
        RunConfig(chaos={"lyapunov": -1})
    with pytest.raises(ParameterError, match="unknown key"):
        RunConfig(chaos={"lyapunov": 1, "lambda": 2})
    with pytest.raises(ParameterError, match="renorm_dt"):
        RunConfig(chaos={"lyapunov": 1, "renorm_dt": 0.0})
    assert RunConfig(chaos={"lyapunov": 0}).chaos is None


def test_chaos_window_fraction_and_cost_are_the_direct_estimate():
    """lyapunov_window = w: the stored exponent is pipsym.lyapunov's over the first w of the
    observation window, from the stored window-start state (an independent call); the chaos
    reductions' own wall time is stored and lies inside the point's."""
    from pipsym.dynamics.lyapunov import lyapunov
    from pipsym.sweep import RunConfig, continuation, run_sweep
    from pipsym.validation import ParameterError

    chaos = {"lyapunov": 1, "lyapunov_window": 0.25, "renorm_dt": 0.5, "method": "rk4",
             "dt": 0.005}
    run = RunConfig(transient=20, window=40, method="rk4", dt=0.005, samples_per_period=8,
                    max_samples=16, chaos=chaos)
    s = continuation(lorenz.__file__, "rho", [28.0], directions=("up",), start="state",
                     y0=(1.0, 1.0, 20.0), run=run)
    ds = run_sweep(s, n_workers=1, progress=False).squeeze()
    lam = float(ds["lyapunov"])
    y_obs = integrate(load(lorenz), [1.0, 1.0, 20.0], [10.0, 28.0, 8.0 / 3.0], (0.0, 40.0),
                      method="rk4", dt=0.005, max_samples=0, outputs=False).y_final
    direct = lyapunov(lorenz, {"rho": 28.0}, y_obs, t0=40.0, t_end=50.0, n_exponents=1,
                      method="rk4", dt=0.005, renorm_dt=0.5)
    assert lam == pytest.approx(direct.lambda1, rel=1e-6)
    # the fixed-step run's stability guard is stored per point: inside RK4's region here
    ratio = float(ds["lyapunov_stability"])
    assert 0.0 < ratio < 1.0 and ratio == pytest.approx(direct.stability["ratio"], rel=1e-6)
    assert 0.0 < float(ds["chaos_seconds"]) < float(ds["elapsed"])
    with pytest.raises(ParameterError, match="lyapunov_window"):
        RunConfig(chaos={"lyapunov": 1, "lyapunov_window": 1.5})

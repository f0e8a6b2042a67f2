"""The model-agnostic runtime: a hand-written user kernel without a family (a forced Duffing
oscillator, tests/toy_kernels/duffing_forced.py) and one without METADATA go through simulate,
grid / continuation / multi-start sweeps, the store, plots and NetCDF, with the generic hooks of
pipsym.plugins; the references are the analytic steady response of the linear oscillator and
the exact harmonic solution."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import pipsym
from pipsym import plots
from pipsym import sweep as S
from pipsym.kernels import load
from pipsym.plugins import GENERIC, Family, carry_drive_phase, family_of, get_family
from pipsym.result import load_result
from pipsym.validation import ParameterError

TOY = Path(__file__).parent / "toy_kernels"
DUFFING = TOY / "duffing_forced.py"


@pytest.fixture(scope="module")
def duffing():
    return load(DUFFING)


def steady(zeta, F, Omega):
    return F / math.sqrt((1.0 - Omega**2) ** 2 + (2.0 * zeta * Omega) ** 2)


def test_generic_family_and_parameters(duffing):
    assert family_of(duffing) is GENERIC and get_family(None) is GENERIC
    p = GENERIC.build_params(duffing, {"Omega": 0.8})
    assert p.tolist() == [0.05, 0.0, 0.1, 0.8]  # METADATA defaults, overridden by name
    with pytest.raises(ParameterError, match="unknown parameter.*Omegaa.*allowed zeta, beta"):
        GENERIC.build_params(duffing, {"Omegaa": 1.0})
    with pytest.raises(ParameterError, match=r"beta = 20 is out of range: allowed 0 <= beta <= 10"):
        GENERIC.build_params(duffing, {"beta": 20.0})
    with pytest.raises(ParameterError, match="zeta = nan .*must be finite"):
        GENERIC.build_params(duffing, {"zeta": math.nan})
    with pytest.raises(ParameterError, match=r"shape \(2,\)"):
        GENERIC.build_params(duffing, [1.0, 2.0])
    with pytest.raises(ParameterError, match="family = 'nope' is not registered"):
        get_family("nope")


def test_simulate_user_kernel_matches_the_steady_response(duffing, tmp_path):
    r = pipsym.simulate(duffing, {"Omega": 0.8}, t_end=400, t_transient=300)
    assert r.success and r.variant == "toy_duffing_forced"
    assert r.amplitude("x") == pytest.approx(steady(0.05, 0.1, 0.8), rel=2e-3)
    # the default RK4 step resolves the drive: at most 1/64 of its period
    assert r.attrs["dt"] <= 2 * math.pi / 0.8 / 64 + 1e-15
    # a spectrum peak at the drive frequency
    assert r.spectrum("x", t_min=300).peaks(1)[0] == pytest.approx(0.8, abs=0.07)
    back = load_result(r.save(tmp_path / "d.nc"))
    np.testing.assert_array_equal(back.y, r.y)
    assert back.params == r.params and back.metadata["drive"]["frequency"] == "Omega"
    assert back.amplitude("x") == r.amplitude("x")
    fig = plots.phase_portrait(r, "x", "v")
    assert len(fig.axes) == 1


def test_kernel_without_metadata_runs_by_name():
    """The harmonic toy kernel declares no METADATA: parameters must be given by name; the
    result equals the exact solution."""
    with pytest.raises(ParameterError, match="missing parameter.*omega"):
        pipsym.simulate(TOY / "harmonic.py", t_end=1.0)
    r = pipsym.simulate(TOY / "harmonic.py", {"omega": 2.0}, y0=[1.0, 0.0], t_end=3.0,
                        method="dopri5", rtol=1e-10, atol=1e-12, dt_out=None)
    exact = load(TOY / "harmonic.py").module.exact(r.t, 1.0, 0.0, 2.0)
    assert np.abs(r.y.T - exact).max() < 1e-7


def test_grid_and_continuation_sweeps_of_a_user_kernel(duffing, tmp_path):
    run = S.RunConfig(transient=150, window=100, first_transient=300, max_poincare=8,
                      n_omega=64, omega_max=4.0)
    omegas = [0.5, 0.8, 1.2]
    grid = S.grid(DUFFING, {"Omega": omegas, "F": [0.1, 0.2]}, run=run, start="default",
                  name="duffing-grid")
    assert grid.builder == "params" and grid.section_state == "v"
    ds = S.run_sweep(grid, tmp_path / "g.zarr", n_workers=1, progress=False)
    assert ds.attrs["family"] == "generic" and int(ds["done"].sum()) == 6
    amp = 0.5 * (ds["y_stats"].sel(stat="max", state="x") - ds["y_stats"].sel(stat="min",
                                                                               state="x"))
    for F in (0.1, 0.2):
        for W in omegas:
            got = float(amp.sel(seed=0, Omega=W, F=F))
            assert got == pytest.approx(steady(0.05, F, W), rel=5e-3), (F, W)
    # continuation up and down along Omega: every point starts where the last one ended, at the
    # same drive phase; the amplitudes are the steady ones either way (beta = 0: one branch)
    cont = S.continuation(DUFFING, "Omega", omegas, run=run, start="default", name="duffing-c")
    dc = S.run_sweep(cont, n_workers=1, progress=False)
    t0 = dc["clock"].sel(clock_field="t_start").values
    assert np.all(t0[:, 0, 1:] < 2 * np.pi / np.array(omegas)[None, 1:] + 1e-12)
    a2 = 0.5 * (dc["y_stats"].sel(stat="max", state="x") - dc["y_stats"].sel(stat="min",
                                                                              state="x"))
    for d in ("up", "down"):
        np.testing.assert_allclose(a2.sel(direction=d, seed=0).values,
                                   [steady(0.05, 0.1, W) for W in omegas], rtol=5e-3)
    # a spectrum peak at the drive, in rad per unit time (the generic frequency unit)
    pk = dc["peaks"].sel(direction="up", seed=0, var="x", rank=1, peak="omega").values
    np.testing.assert_allclose(pk, omegas, atol=0.08)
    assert plots.sweep_lines(dc, "y_stats", state="x").axes
    assert plots.bifurcation(dc, "x").axes


def test_multistart_of_a_user_kernel_is_reproducible(duffing):
    run = S.RunConfig(transient=5, window=5, max_poincare=0, spectra=())
    m = S.multistart(DUFFING, {"beta": [0.0, 1.0]}, seeds=(1, 2), run=run)
    a = S.run_sweep(m, n_workers=1, progress=False)
    b = S.run_sweep(m, n_workers=1, progress=False)
    np.testing.assert_array_equal(a["y_final"].values, b["y_final"].values)
    assert not np.array_equal(a["y_final"].sel(seed=1).values, a["y_final"].sel(seed=2).values)
    with pytest.raises(ParameterError, match="'Ur' is not a sweep input of builder 'params'"):
        S.grid(DUFFING, {"Ur": [1.0]})


def test_carry_drive_phase_keeps_the_phase():
    y = np.array([0.3, -1.0, 7.0])
    y0, t0 = carry_drive_phase(y, 10.0, 0.7, 1.1, angles=(2,), rates=(1,))
    phi = 7.0
    assert 0 <= t0 < 2 * math.pi / 1.1
    assert math.isclose(1.1 * t0 % (2 * math.pi), phi % (2 * math.pi), abs_tol=1e-12)
    assert math.isclose(y0[2] - 1.1 * t0, y[2] - phi, abs_tol=1e-12)
    assert math.isclose(y0[1] - 1.1, y[1] - 0.7, abs_tol=1e-12) and y0[0] == y[0]


def test_a_registered_family_adds_reductions(monkeypatch):
    class Peaky(Family):
        name = "peaky"

        def reduction_layout(self, kernel):
            return {"x_final_sq": ((), (), "f8", np.nan)}

        def reductions(self, kernel, raw, p):
            return {"x_final_sq": float(raw.y_final[0] ** 2)}

    from pipsym import plugins

    plugins.register_family(Peaky())
    module = S.cached_kernel(S.kernel_ref(DUFFING)).module  # the module the sweep loads
    monkeypatch.setattr(module, "METADATA", dict(module.METADATA, family="peaky"))
    s = S.grid(DUFFING, {"Omega": [0.5]}, run=S.RunConfig(transient=1, window=1,
                                                         max_poincare=0, spectra=()))
    ds = S.run_sweep(s, n_workers=1, progress=False)
    assert ds.attrs["family"] == "peaky"
    assert float(ds["x_final_sq"].squeeze()) == pytest.approx(
        float(ds["y_final"].sel(state="x").squeeze()) ** 2)

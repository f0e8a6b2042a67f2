"""simulate() and its result: the paper's single-run claims C2, C5, C6, convergence, I/O and
bad input."""

import numpy as np
import pytest

import pipsym
from pipsym import pip
from pipsym.params import ParameterError, paper_groups, single_riser_groups
from pipsym.pip import whirl_state
from pipsym.pip.paper.cases import run_case
from pipsym.pip.paper.figures import FIGURES
from pipsym.result import load_result


def case_claims(name, runs):
    return FIGURES[name].claims(runs, True)


def _rolling_backward_start(g):
    """In contact, rolling backwards without slip (chi' = -Omega_0 R_od/R_0)."""
    return whirl_state("pip_dry", g, "backward")


def test_C2_forward_whirl_off_contact():
    """Ur = 0, mu0 = 0.02: off contact the drill string whirls forward at the drive speed."""
    g = paper_groups("pip_dry", Ur=0, mu0=0.02, drive=1.5)
    r = pipsym.simulate("pip_dry", g, t_end=500, t_transient=300)
    assert r.success
    assert pip.contact_fraction(r) == 0.0
    assert pip.mean_whirl_speed(r) / g.Omega_0 == pytest.approx(1.0, abs=2e-3)
    assert pip.regime(r) == "free"


@pytest.mark.parametrize("drive", [1.5, 3.0])
def test_C2_continuous_contact_backward_whirl(drive):
    """... and in continuous contact it whirls backward at -Omega_0 R_od/R_0 (E7: R_od, the
    rolling-without-slip rate, not the printed R_or)."""
    g = paper_groups("pip_dry", Ur=0, mu0=0.02, drive=drive)
    r = pipsym.simulate("pip_dry", g, t_end=500, t_transient=300, y0=_rolling_backward_start(g))
    assert pip.contact_fraction(r) == 1.0
    assert pip.mean_whirl_speed(r) / g.Omega_0 == pytest.approx(-g.R_od / g.R_0, rel=5e-3)
    assert pip.regime(r) == "backward"


def test_C5_following_whirling_fig9():
    """Ur = 6, mu0 = 0.2, 1.04 Omega_ld: continuous contact, mean chi' ~ 0 while the
    instantaneous chi' reaches several times Omega_0, FW/BW switches within each cycle, and the
    drill string follows the riser (y_d, y_r nearly in step)."""
    runs = run_case("fig9", quick=True)
    c5 = case_claims("fig9", runs)["C5"]
    assert c5["contact_fraction"] > 0.95
    assert abs(c5["mean_whirl_over_drive"]) < 0.2
    assert 3.0 < c5["peak_whirl_over_drive"] < 10.0
    assert c5["switches_per_cf_cycle"] >= 2
    assert c5["corr_y_d_y_r"] > 0.95
    assert pip.regime(runs[0]) == "following"


def test_C6_backward_whirl_fig10():
    """3.64 Omega_ld: backward whirl near -R_od/R_0 Omega_0 with stick-slip in v_r."""
    runs = run_case("fig10", quick=True)
    c6 = case_claims("fig10", runs)["C6"]
    assert c6["mean_whirl_over_drive"] == pytest.approx(-5.0, rel=0.15)
    assert c6["contact_fraction"] > 0.9
    assert c6["stick_fraction_in_contact"] > 0.0


def test_rk4_is_fourth_order_on_a_smooth_case():
    """The single riser in flow is smooth: the error at tau = 20 falls 16x per halving."""
    g = single_riser_groups(Ur=6.0)
    y0 = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    ref = pipsym.simulate("riser_viv", g, t_end=20, dt=1e-3, y0=y0, dt_out=None)
    errs = []
    for dt in (0.08, 0.04, 0.02):
        r = pipsym.simulate("riser_viv", g, t_end=20, dt=dt, y0=y0, dt_out=None)
        errs.append(np.abs(r.raw.y_final - ref.raw.y_final).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 3.7) & (orders < 4.4)), orders


def test_adaptive_agrees_with_rk4():
    g = single_riser_groups(Ur=6.0)
    y0 = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    rk = pipsym.simulate("riser_viv", g, t_end=200, dt=0.01, y0=y0, dt_out=None)
    dp = pipsym.simulate("riser_viv", g, t_end=200, method="dopri5", rtol=1e-10, atol=1e-12,
                         y0=y0, dt_out=None)
    assert np.abs(rk.raw.y_final - dp.raw.y_final).max() < 1e-5
    # and on a contact case, over a window before trajectories separate
    gp = paper_groups("pip_dry", Ur=0, mu0=0.02, drive=3.0)
    y0 = _rolling_backward_start(gp)
    rk = pipsym.simulate("pip_dry", gp, t_end=5, dt=2e-4, y0=y0, dt_out=None)
    dp = pipsym.simulate("pip_dry", gp, t_end=5, method="dopri5", rtol=1e-10, atol=1e-12, y0=y0,
                         dt_out=None)
    assert np.abs(rk.raw.y_final - dp.raw.y_final).max() < 1e-3


def test_result_round_trips_through_netcdf(tmp_path):
    g = paper_groups("pip_viv", Ur=6, mu0=0.2, drive=1.04)
    r = pipsym.simulate("pip_viv", g, t_end=20, dt_out=0.1)
    path = r.save(tmp_path / "run.nc")
    back = load_result(path)
    np.testing.assert_array_equal(back.t, r.t)
    np.testing.assert_array_equal(back.y, r.y)
    np.testing.assert_array_equal(back["v_r"], r["v_r"])
    assert back.params == r.params
    assert pip.mean_whirl_speed(back) == pip.mean_whirl_speed(r)
    assert pip.cf_amplitude(back) == pip.cf_amplitude(r)
    assert back.status == r.status and back.message == r.message
    ds = r.to_xarray()
    assert set(r.state_names) <= set(ds.data_vars)


def test_named_access_and_derived_quantities():
    g = paper_groups("pip_viv", Ur=6, mu0=0.2, drive=1.04)
    r = pipsym.simulate("pip_viv", g, t_end=10, dt_out=0.1)
    assert r.y.shape == (12, r.t.size)
    np.testing.assert_array_equal(r["y_r"], r.y[4])
    np.testing.assert_allclose(pip.gamma_ratio(r), r["Gamma"] / g.R_0)
    with pytest.raises(KeyError, match="neither a state"):
        r["nope"]


def test_bad_input_names_the_problem():
    g = paper_groups("pip_viv", Ur=6, mu0=0.2, drive=1.04)
    with pytest.raises(ParameterError, match="dt = 0.1 is too large"):
        pipsym.simulate("pip_viv", g, dt=0.1)
    with pytest.raises(ParameterError, match="Ur = 0"):
        paper_groups("pip_viv", Ur=0)
    with pytest.raises(ParameterError, match="12 entries"):
        pipsym.simulate("pip_viv", g, y0=np.zeros(3))
    with pytest.raises(ParameterError, match="t_end"):
        pipsym.simulate("pip_viv", g, t_end=-1)
    with pytest.raises(ParameterError, match="pip_dry"):
        pipsym.simulate("pip_viv", paper_groups("pip_dry", Ur=0))


def test_runaway_ends_the_run_with_a_message():
    """A run that leaves the allowed range stops with status -1, saying when and where."""
    g = paper_groups("pip_viv", Ur=6, mu0=0.2, drive=1.04)
    r = pipsym.simulate("pip_viv", g, t_end=50, runaway=0.5)
    assert r.status == -1 and not r.success
    assert "t =" in r.message or "tau" in r.message
    assert np.all(np.isfinite(r.y))
    with pytest.raises(pipsym.integrate.SimulationError):
        pipsym.simulate("pip_viv", g, t_end=50, runaway=0.5, raise_on_failure=True)


def test_single_riser_default_step_does_not_blow_up():
    """The single riser has no contact: its RK4 stability limit alone (~0.75 at Ur = 6) let the
    self-excited wake blow up. The default step also resolves the fastest free mode (50 steps
    per period), so default runs and a default continuation in Ur finish everywhere."""
    from pipsym.pip.steps import STEPS_PER_PERIOD, default_dt
    from pipsym.sweep import continuation, run_sweep

    for Ur in (2.0, 6.0, 12.0):
        g = single_riser_groups(Ur)
        assert default_dt(g) <= 2 * np.pi / STEPS_PER_PERIOD / min(1.0, 1 / g.Omega_lr) + 1e-15
        res = pipsym.simulate("riser_viv", g, t_end=200.0)
        assert res.success, res.message
        assert 1.5 < np.abs(res["q"][res.t > 100]).max() < 20.0  # a bounded wake limit cycle
    ds = run_sweep(continuation("riser_viv", "Ur", [3.0, 6.0, 9.0], directions=("up",)),
                   n_workers=1, progress=False)
    assert (ds["status"].values >= 0).all(), ds["message"].values

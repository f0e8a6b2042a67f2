"""lambda_1 on the PIP (Fig. 8: Ur = 6, mu0 = 0.2): the variational (tangent-map) estimate
against the independent two-trajectory estimate (issue 10).

Why the comparison is made along one reference orbit. In region II the orbit is chaotic with
lambda_1 ~ 0.5 per unit time, so two runs by different integrators (or tolerances) separate
after ~30 time units and their finite-time exponents are then statistically independent: a 5 %
agreement of two independent runs would need ~10^4 time units (the blocked error of a 50-unit
run is ~40 %). The two-trajectory result stores its reference states and separation directions
at every renormalization; the variational growth of the same directions along the same orbit
pieces (``pipsym.integrate.tangent``, with saltation at the located contact switches) must then
give the same rates up to the finite-difference error of the separation d0 = 1e-6, interval by
interval. In region I (following whirl, lambda_1 <= 0) trajectories do not separate, and
``pipsym.lyapunov`` itself is compared with the two-trajectory estimate from the same start.
"""

import numpy as np

from pipsym.dynamics.two_trajectory import _shifted, _time_frame, two_trajectory
from pipsym.integrate import integrate
from pipsym.integrate.tangent import tangent
from pipsym.kernels import load
from pipsym.pip import paper_groups
from pipsym.plugins import family_of

T_START = 150.0  # transient (DOPRI5) before the comparison window
TOL = {"rtol": 1e-8, "atol": 1e-10}


def _settled(drive: float):
    k = load("pip_viv")
    p = np.asarray(paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=drive).to_array())
    y0 = family_of(k).default_state(k, p)
    y = integrate(k, y0, p, (0.0, T_START), method="dopri5", max_samples=0, outputs=False,
                  **TOL).y_final
    return k, p, y


def _variational_rates(k, p, r) -> np.ndarray:
    """log |Phi_i v_i| / tau along the two-trajectory reference (same frame, same v_i)."""
    frame = _time_frame(k, p)
    rates = np.empty(r.n_intervals)
    for i in range(r.n_intervals):
        ts, ys = _shifted(r.t_running[i] - r.tau, r.reference[i], frame)
        tr = tangent(k, ys, p, (ts, ts + r.tau), method="dopri5",
                     phi0=r.separation[i][:, None], **TOL)
        assert tr.status == 0
        rates[i] = np.log(np.linalg.norm(tr.phi[:, 0])) / r.tau
    return rates


def test_region_ii_chaos_variational_equals_two_trajectory():
    """Omega_0 = 2.5 Omega_ld (region II): lambda_1 > 0 and the two estimates agree to 5 %."""
    k, p, y = _settled(2.5)
    r = two_trajectory(k, p, y, t0=T_START, t_end=T_START + 40.0, renorm_dt=0.5, d0=1e-6)
    var = _variational_rates(k, p, r)
    lam_var = float(np.mean(var))
    assert lam_var > 0.1  # chaotic
    assert abs(r.lambda1 - lam_var) < 0.05 * lam_var
    # interval by interval, not only on average (contact switches in most intervals)
    assert np.median(np.abs(r.rates - var)) < 1e-3


def test_region_i_following_whirl_lyapunov_equals_two_trajectory():
    """Omega_0 = 1.04 Omega_ld (region I, following whirl in continuous contact): lambda_1 ~ 0
    from pipsym.lyapunov and from two trajectories, within 0.005 (same start, same first
    direction e_1, same renormalization interval).

    The first interval is left out of both: e_1 (x_d) is the stiff contact direction, where a
    separation of 1e-6 drives the contact mode (Omega_rb ~ 330) at velocities of half the stick
    band v_st and is not linear; once the direction has turned into the slow subspace (one
    interval) the two agree interval by interval."""
    import pipsym

    k, p, y = _settled(1.04)
    t_end = T_START + 40.0
    lyap = pipsym.lyapunov(k, p, y, t0=T_START, t_end=t_end, n_exponents=1, method="dopri5",
                           renorm_dt=0.5, **TOL)
    e1 = np.eye(k.n_states)[0]
    r = two_trajectory(k, p, y, t0=T_START, t_end=t_end, renorm_dt=0.5, d0=1e-6,
                       direction=e1)
    lam_var = float(np.sum(lyap.log_r[1:, 0]) / np.sum(lyap.tau[1:]))
    lam_tt = float(np.mean(r.rates[1:]))
    assert abs(lam_tt) < 0.1
    assert abs(lam_var - lam_tt) < 0.005
    var = _variational_rates(k, p, r)
    assert abs(float(np.mean(var[1:])) - lam_tt) < 0.005
    assert np.median(np.abs(r.rates[1:] - var[1:])) < 1e-3


def test_rk4_and_dopri5_agree_at_converged_settings_in_the_stick_band():
    """Fig. 10's case (many stick/slip and contact switches): the first six exponents over one
    window from one start by RK4 at dt = 2.5e-4 and by DOPRI5+events at rtol 1e-8 and 1e-10
    (measured over 20 units: within 4e-4 and 1e-5). The paper's RK4 step 2e-3 is far from
    converged for the tangent dynamics (it does not resolve the stick mode: exponents of
    O(10))."""
    import pipsym

    k = load("pip_viv")
    p = np.asarray(paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=3.64).to_array())
    y = integrate(k, family_of(k).default_state(k, p), p, (0.0, 40.0), method="dopri5",
                  max_samples=0, outputs=False, **TOL).y_final

    def lam(method, **kw):
        return pipsym.lyapunov(k, p, y, t0=40.0, t_end=48.0, n_exponents=6, method=method,
                               renorm_dt=0.5, **kw).exponents

    ref = lam("dopri5", rtol=1e-10, atol=1e-12)
    assert np.abs(lam("dopri5", **TOL) - ref).max() < 1e-4
    assert np.abs(lam("rk4", dt=2.5e-4) - ref).max() < 2e-3
    assert np.abs(lam("rk4", dt=2e-3) - ref).max() > 0.05


def test_large_separation_leaves_the_linear_regime():
    """The interval-by-interval check has teeth: a separation outside the linear regime
    (d0 = 1e-3, beyond the stick band v_st = 6.6e-4) misses the variational rates by far more
    than one inside it (d0 = 1e-6) over the same window (measured: medians 1.2e-3 and 5e-6)."""
    k, p, y = _settled(2.5)
    miss = {}
    for d0 in (1e-3, 1e-6):
        r = two_trajectory(k, p, y, t0=T_START, t_end=T_START + 10.0, renorm_dt=0.5, d0=d0)
        miss[d0] = np.median(np.abs(r.rates - _variational_rates(k, p, r)))
    assert miss[1e-3] > 1e-3 and miss[1e-3] > 30 * miss[1e-6], miss

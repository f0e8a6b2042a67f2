"""Event location on the PIP kernels: the generator's switching functions (contact Delta,
stick/slip |v_r| - v_st) are located by DOPRI5 so that the state sits on the surface, and the
located solution converges at the method's order through impacts."""

import numpy as np

import pipsym
from pipsym.integrate import integrate
from pipsym.kernels import load
from pipsym.params import paper_groups


def test_generator_emits_the_switching_functions():
    for name in ("pip_viv", "pip_dry", "pip_viv_e6"):
        assert load(name).event_names == ("Delta", "slip")
    assert load("pip_viv_e14").event_names == ("Delta", "slip", "tension")
    assert load("riser_viv").event_names == ()


def test_located_events_lie_on_the_switching_surface():
    k = load("pip_viv")
    g = paper_groups("pip_viv", Ur=6, mu0=0.2, drive=3.64)
    r = pipsym.simulate(k, g, t_end=20, method="dopri5", rtol=1e-8, atol=1e-10)
    raw = r.raw
    assert raw.n_located > 10
    p = g.to_array()
    ev = np.empty(len(k.event_names))
    worst = 0.0
    for t, i, y in zip(raw.event_t, raw.event_index, raw.event_y, strict=True):
        k.events(t, y, p, ev)
        scale = g.R_0 if k.event_names[i] == "Delta" else g.v_st
        worst = max(worst, abs(ev[i]) / scale)
    assert worst < 1e-8, worst


def test_located_solution_converges_through_impacts():
    """Ur = 0 from a start off the wall: free flight, impacts and rebounds. Fixed-step DOPRI5
    with event location converges at about 5th order; without location it degrades."""
    k = load("pip_dry")
    g = paper_groups("pip_dry", Ur=0, mu0=0.02, drive=3.0)
    y0 = np.zeros(10)
    y0[0], y0[6], y0[7] = 0.5 * g.R_0, 0.3, g.Omega_0
    p = g.to_array()
    span = (0.0, 3.0)
    ref = integrate(k, y0, p, span, method="dopri5", rtol=1e-12, atol=1e-14, max_samples=0)
    assert ref.n_located > 2  # the run does cross the contact surface

    def err(dt, events):
        r = integrate(k, y0, p, span, method="dopri5", adaptive=False, dt=dt, events=events,
                      max_samples=0)
        return np.abs(r.y_final - ref.y_final).max()

    located = [err(dt, True) for dt in (8e-4, 4e-4, 2e-4)]
    orders = np.log2(np.array(located[:-1]) / np.array(located[1:]))
    assert orders.min() > 3.7 and orders.mean() > 4.2, (located, orders)
    assert err(2e-4, False) > 10 * located[-1]

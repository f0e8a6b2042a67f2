"""The paper's sweep claims (MODEL.md section 7) on quick sweeps: C1, C3, C4, C7, C8.

Each test asserts what the model does. Where the paper's claim does not reproduce with Table 2's
parameters (C7, C8 with the wake coupling A = 20), the test asserts the model's behaviour and the
finding of the wake investigation (A = 10 reproduces the single riser's lock-in range); the
report (``pipsym reproduce``) gives the numbers.
"""

from __future__ import annotations

import numpy as np
import pytest

from pipsym import pip
from pipsym import sweep as S
from pipsym.kernels import load
from pipsym.params import coupling_frequency, paper_groups
from pipsym.pip.paper.sweeps import OMEGA_C, lockin_range

SHORT = S.RunConfig(transient=8, window=8, first_transient=16, max_poincare=0, spectra=())


def _line(ds, direction: str):
    return ds.sel(direction=direction, seed=ds["seed"].values[0])


# ---------------------------------------------------------------------------------------------
# C1: coupling frequency and the riser resonance near it (Ur = 0)
# ---------------------------------------------------------------------------------------------


def test_c1_coupling_frequency():
    g = paper_groups("pip_dry", Ur=0.0, mu0=0.02, drive=1.0)
    assert abs(coupling_frequency(g) / g.Omega_ld - 1.8425) < 5e-4
    assert abs(OMEGA_C - 1.8425) < 5e-4


def test_c1_riser_resonance_near_omega_c_in_backward_whirl():
    """Sweeping the drive down through Omega_c in continuous-contact backward whirl, the riser's
    maximum radial displacement peaks at Omega_0 ~ Omega_c: the drive (the unbalance), not the
    backward whirl speed 5 Omega_0, excites the coupled mode, as section 3.1 says."""
    drives = np.round(np.arange(1.2, 2.61, 0.1), 6)
    g = paper_groups("pip_dry", Ur=0.0, mu0=0.02, drive=2.6)
    s = S.continuation("pip_dry", "drive", drives, fixed={"Ur": 0.0, "mu0": 0.02},
                       directions=("down",), start="state",
                       y0=tuple(pip.whirl_state("pip_dry", g, "backward")),
                       run=S.RunConfig(transient=8, window=8, first_transient=40,
                                       poincare="none", spectra=()))
    x = _line(S.run_sweep(s, n_workers=1, progress=False), "down")
    ratio = x["whirl_ratio"].values
    assert np.all(np.abs(ratio + 5.0) < 0.05), ratio  # chi' = -Omega_0 R_od / R_0 (C2, E7)
    assert np.all(x["contact_fraction"].values > 0.99)
    rr = x["rr_max"].values
    k = int(np.argmax(rr[(drives > 1.45) & (drives < 2.35)])) + int(np.sum(drives <= 1.45))
    assert abs(drives[k] - OMEGA_C) <= 0.25, (drives[k], rr)
    assert rr[k] > 1.5 * rr[drives == 2.1][0]


# ---------------------------------------------------------------------------------------------
# C3: Ur = 2.5, mu0 = 0.01 - forward whirl locks to the drive at high speed, CF drops
# ---------------------------------------------------------------------------------------------


def test_c3_forward_whirl_settles_and_suppresses_cf():
    g = paper_groups("pip_viv", Ur=2.5, mu0=0.01, drive=9.5)
    s = S.continuation("pip_viv", "drive", [7.5, 8.5, 9.5], fixed={"Ur": 2.5, "mu0": 0.01},
                       directions=("down",), start="state",
                       y0=tuple(pip.whirl_state("pip_viv", g, "forward")), run=SHORT)
    hi = _line(S.run_sweep(s, n_workers=1, progress=False), "down")
    assert np.all(np.abs(hi["whirl_ratio"].values - 1.0) < 0.01)  # region III: chi' = Omega_0
    assert np.all(hi["contact_fraction"].values > 0.99)
    m = S.multistart("pip_viv", {"drive": [1.0, 2.0, 3.0]}, seeds=(0,),
                     fixed={"Ur": 2.5, "mu0": 0.01}, run=SHORT)
    lo = S.run_sweep(m, n_workers=1, progress=False).sel(seed=0)
    # region I: collisions, the mean whirl speed is not the drive
    assert np.all(np.abs(lo["whirl_ratio"].values - 1.0) > 0.3)
    assert np.all(lo["contact_fraction"].values < 0.9)
    # "a sharp decrease in the cross-flow amplitude" once the whirl is stable
    assert hi["cf_amplitude"].max() < 0.7 * lo["cf_amplitude"].mean()


# ---------------------------------------------------------------------------------------------
# C4: Ur = 6, mu0 = 0.2 - following whirl, chaos near Omega_c, backward whirl suppressing CF
# ---------------------------------------------------------------------------------------------


def test_c4_three_regions():
    drives = [0.5, 1.04, 1.5, 2.5, 2.8, 3.1, 4.0, 5.0, 7.0]
    s = S.continuation("pip_viv", "drive", drives, fixed={"Ur": 6.0, "mu0": 0.2},
                       directions=("up",), run=SHORT)
    x = _line(S.run_sweep(s, n_workers=1, progress=False), "up")
    r = x["whirl_ratio"].values
    cf = x["contact_fraction"].values
    amp = x["cf_amplitude"].values
    d = np.asarray(drives)
    one = d <= 1.5  # region I: continuous contact, mean chi' ~ 0 (following whirl)
    assert np.all(cf[one] > 0.99) and np.all(np.abs(r[one]) < 0.25)
    two = (d > 2.0) & (d < 3.5)  # region II, above Omega_c: contact lost, collisions
    assert np.all(cf[two] < 0.9)
    assert np.all((r[two] < -0.5) & (r[two] > -4.5))
    three = d >= 4.0  # region III: continuous-contact backward whirl
    assert np.all(np.abs(r[three] + 5.0) < 0.1) and np.all(cf[three] > 0.99)
    assert amp[-1] < 0.9 * amp[1]  # the backward whirl suppresses the CF amplitude


# ---------------------------------------------------------------------------------------------
# C7, C8: lock-in of the single riser and of the PIP; the wake coupling
# ---------------------------------------------------------------------------------------------

URS = np.round(np.arange(2.0, 14.01, 0.5), 6)
PIP_URS = np.round(np.arange(3.0, 10.01, 0.5), 6)
UR_RUN = S.RunConfig(transient=15, window=15, max_poincare=0)


def _single(A: float | None):
    fixed = {} if A is None else {"A": A}
    s = S.continuation("riser_viv", "Ur", URS, fixed=fixed, builder="single_riser",
                       start="default", directions=("up",),
                       run=S.RunConfig(transient=15, window=15, dt=0.02, max_poincare=0))
    return _line(S.run_sweep(s, n_workers=1, progress=False), "up")


@pytest.fixture(scope="module")
def pip_a10():
    out = {}
    for gap in (5.0, 2.5):
        s = S.continuation("pip_viv", "Ur", PIP_URS,
                           fixed={"mu0": 0.2, "drive": 3.64, "gap_ratio": gap, "A": 10.0},
                           start="default", directions=("up",), run=UR_RUN)
        out[gap] = _line(S.run_sweep(s, progress=False), "up")
    return out


def test_e10_is_the_added_mass_factor_pi():
    """The literal added mass (E10) differs from the default only by C_a -> C_a / pi, which is
    how the wake investigation runs it for the riser (no riser_viv_e10 kernel)."""
    a, b = load("pip_viv"), load("pip_viv_e10")
    g = paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=2.0)
    rng = np.random.default_rng(3)
    for _ in range(5):
        y = rng.normal(scale=0.1, size=a.n_states)
        fa = a.eval_rhs(0.7, y, g.replace(C_a=1.0 / np.pi).to_array())
        fb = b.eval_rhs(0.7, y, g.to_array())
        assert np.allclose(fa, fb, rtol=1e-12, atol=1e-14)


def test_c7_single_riser_lockin_table2_is_wider_than_the_paper():
    """With Table 2's A = 20 the tuned single riser locks in over about [3.5, 13.5], far wider
    than the paper's [4, 9], with CF amplitudes above 2 d_or (MODEL.md's first transcription saw
    the same)."""
    lo, hi, pk, amax = lockin_range(URS, _single(None)["cf_amplitude"].values)
    assert lo <= 4.0 and hi >= 11.0 and pk >= 9.5 and amax > 1.8


def test_c7_single_riser_lockin_with_half_the_wake_coupling():
    """A = 10 reproduces the single riser of C7: lock-in about [4, 9], peak at Ur ~ 8."""
    lo, hi, pk, amax = lockin_range(URS, _single(10.0)["cf_amplitude"].values)
    assert 3.5 <= lo <= 4.5 and 8.5 <= hi <= 9.5 and 7.5 <= pk <= 8.75, (lo, hi, pk)


def test_c7_pip_narrows_lockin_and_lowers_cf(pip_a10):
    """With A = 10 the PIP (gap ratio 5, backward whirl at Omega_0 = 3.64 Omega_ld) locks in
    over about [3.5, 7] with its peak near Ur = 6-6.5 and a lower CF amplitude than the single
    riser (C7: [3.8, 7], peak at 6)."""
    x = pip_a10[5.0]
    lo, hi, pk, amax = lockin_range(PIP_URS, x["cf_amplitude"].values)
    single = _single(10.0)
    assert 6.5 <= hi <= 7.5 and 5.5 <= pk <= 7.0, (lo, hi, pk)
    assert amax < 0.8 * float(single["cf_amplitude"].max())
    out = PIP_URS >= 8.0
    assert np.all(np.abs(x["whirl_ratio"].values[out] + 5.0) < 0.1)  # backward whirl


def test_c8_smaller_gap_ratio_larger_amplitudes(pip_a10):
    """Gap ratio 2.5 against 5 (A = 10): larger CF and IL amplitudes in the lock-in region, and
    the backward whirl at -Omega_0 R_od / R_0 = -2.5 Omega_0 outside it."""
    g5, g25 = pip_a10[5.0], pip_a10[2.5]
    assert float(g25["cf_amplitude"].max()) > 1.1 * float(g5["cf_amplitude"].max())
    assert float(g25["il_amplitude"].max()) > 1.1 * float(g5["il_amplitude"].max())
    before = PIP_URS <= 4.0
    assert np.all(np.abs(g25["whirl_ratio"].values[before] + 2.5) < 0.1)

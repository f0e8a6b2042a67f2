"""generated/ is fresh and reproducible; kernels load, check their inputs and avoid SymPy."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pipsym.kernels import KernelError, available_variants, load


def test_every_variant_is_shipped():
    from pipsym.derive.models.variants import variant_names

    assert set(variant_names()) == set(available_variants())


def test_stamps_are_fresh():
    from pipsym.derive.build import check_all

    assert check_all() == []


def test_regenerating_gives_identical_bytes(tmp_path):
    """Freshness: regenerate into a temporary folder (twice, in fresh processes with different
    hash seeds) and compare bytes with generated/."""
    from pipsym.derive.build import GENERATED_DIR

    names = ["pip_dry", "riser_viv"]  # the full set is checked by `pipsym derive --check --full`
    outs = []
    for seed in ("1", "2"):
        out = tmp_path / seed
        subprocess.run(
            [sys.executable, "-m", "pipsym.derive", "--out", str(out), "--jobs", "1",
             *[a for n in names for a in ("--variant", n)]],
            check=True, capture_output=True, env={"PYTHONHASHSEED": seed, "PATH": ""},
        )
        outs.append(out)
    for n in names:
        committed = (GENERATED_DIR / f"{n}.py").read_bytes()
        assert (outs[0] / f"{n}.py").read_bytes() == committed
        assert (outs[1] / f"{n}.py").read_bytes() == committed


def test_check_names_a_hand_edited_file(tmp_path):
    import shutil

    from pipsym.derive.build import GENERATED_DIR, check_all

    for p in GENERATED_DIR.glob("*.py"):
        shutil.copy(p, tmp_path / p.name)
    path = tmp_path / "pip_dry.py"
    path.write_text(path.read_text().replace("out[0] = dx_d", "out[0] = 2*dx_d"))
    (tmp_path / "stray.py").write_text("x = 1\n")
    stale = check_all(tmp_path)
    assert any("pip_dry.py (edited by hand)" in s for s in stale)
    assert any("stray.py" in s for s in stale)


def test_runtime_does_not_import_sympy():
    code = ("import sys, numpy as np, pipsym; from pipsym.kernels import load; k = load('pip_viv');"
            "k.eval_rhs(0.0, np.zeros(12) + 0.01, np.ones(27)); print('sympy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    assert out.stdout.strip() == "False"


def test_kernel_interface_and_bad_input():
    k = load("pip_viv")
    assert k.n_states == 12 and len(k.param_names) == 27
    assert k.event_names[:2] == ("Delta", "slip")
    with pytest.raises(KernelError, match="27 entries"):
        k.eval_rhs(0.0, np.zeros(12), np.ones(5))
    with pytest.raises(KernelError, match="12 entries"):
        k.eval_rhs(0.0, np.zeros(3), np.ones(27))
    with pytest.raises(KernelError, match="non-finite.*x_r"):
        y = np.zeros(12)
        y[3] = np.nan
        k.eval_rhs(0.0, y, np.ones(27))
    with pytest.raises(KernelError, match="unknown variant 'pip_vvi'.*pip_viv"):
        load("pip_vvi")


def test_free_flight_at_the_centre_is_finite():
    """At Gamma = 0 the unit normal is undefined, but free flight must not produce NaN."""
    from pipsym.params import paper_groups

    k = load("pip_viv")
    p = paper_groups("pip_viv").to_array()
    dy = k.eval_rhs(0.0, np.zeros(12), p)
    assert np.all(np.isfinite(dy))


def test_user_variant_from_python(tmp_path):
    """Build a variant with options from Python, emit it anywhere, load it, run it."""
    from pipsym.derive import ModelOptions, build_pip_model, write_kernel

    model = build_pip_model("my_riser", drill_string=False,
                            options=ModelOptions(added_mass="literal"))
    path = write_kernel(model, tmp_path)
    k = load(path)
    assert k.name == "my_riser" and k.options["added_mass"] == "literal"
    assert k.state_names == ("x_r", "y_r", "q", "dx_r", "dy_r", "dq")
    dy = k.eval_rhs(0.0, np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0]), np.ones(11) * 0.5)
    assert np.all(np.isfinite(dy)) and dy[5] != 0


@pytest.mark.parametrize("variant", available_variants())
def test_event_gradients_match_finite_differences(variant):
    """events_jac and events_dt (kernel contract v2, for saltation matrices) equal central
    finite differences of events at random states, parameters and times."""
    k = load(variant)
    rng = np.random.default_rng(7)
    h = 1e-6
    for _ in range(5):
        y = rng.uniform(-1.0, 1.0, k.n_states)
        p = rng.uniform(0.2, 1.5, len(k.param_names))
        t = float(rng.uniform(0.0, 10.0))
        grad, dt = k.eval_events_jac(t, y, p), k.eval_events_dt(t, y, p)
        assert grad.shape == (k.n_events, k.n_states) and dt.shape == (k.n_events,)
        fd = np.empty_like(grad)
        for j in range(k.n_states):
            e = np.zeros(k.n_states)
            e[j] = h
            fd[:, j] = (k.eval_events(t, y + e, p) - k.eval_events(t, y - e, p)) / (2 * h)
        fd_t = (k.eval_events(t + h, y, p) - k.eval_events(t - h, y, p)) / (2 * h)
        np.testing.assert_allclose(grad, fd, rtol=1e-6, atol=1e-7)
        np.testing.assert_allclose(dt, fd_t, rtol=1e-6, atol=1e-7)


def test_metadata_of_the_shipped_variants():
    """METADATA is emitted, not inferred from names: family, parameter builder and drive."""
    k = load("pip_viv_e9")
    assert k.family == "pip" and k.param_set == "pip_viv"
    assert k.drive == {"frequency": "Omega_0", "angle_states": ["psi"]}
    assert k.angle_states == ("psi",) and "Hou et al." in k.description
    r = load("riser_viv_e9")
    assert r.param_set == "riser_viv" and r.drive is None and r.n_events == 0
    assert load("pip_dry").param_set == "pip_dry"
    src = (Path(k.module.__file__)).read_text()
    assert "Kernel ``pip_viv_e9``" in src and "PIP variant" not in src.split("\n", 1)[0]


_ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("kernel", ["pip_viv", str(_ROOT / "examples/generated/jeffcott_rub.py")])
def test_rhs_outputs_is_rhs_and_outputs_in_one_pass(kernel):
    """The fused kernel (derive.bodies._fused_body) writes rhs bit for bit and
    outputs to rounding, at states in free flight, in contact, sticking and slipping."""
    k = load(kernel)
    m = k.module
    assert m.HAS_RHS_OUTPUTS
    rng = np.random.default_rng(3)
    dy, dy_ref = np.empty(k.n_states), np.empty(k.n_states)
    out, out_ref = np.full(len(k.output_names), np.nan), np.empty(len(k.output_names))
    for _ in range(40):
        y = rng.uniform(-1.5, 1.5, k.n_states)
        p = rng.uniform(0.05, 1.5, len(k.param_names))
        m.rhs(0.7, y, p, dy_ref)
        m.outputs(0.7, y, p, out_ref)
        m.rhs_outputs(0.7, y, p, dy, out)
        assert np.array_equal(dy, dy_ref)
        np.testing.assert_allclose(out, out_ref, rtol=1e-13, atol=1e-13)


def test_sine_and_cosine_of_one_angle_compile_to_one_sincos_call():
    """The emitter puts sin(psi) and cos(psi) side by side, so LLVM emits one libm sincos
    call for them (as gcc does for the C anchor) instead of a sin and a cos."""
    import numba

    rhs = numba.njit(error_model="numpy")(load("pip_viv").module.rhs.py_func)
    rhs(0.0, np.zeros(12), np.ones(27), np.empty(12))
    calls = [ln.split("$")[1].split(",")[0] for ln in rhs.inspect_asm(rhs.signatures[0])
             .splitlines() if "movabsq\t$" in ln]
    assert calls.count("sincos") == 1
    assert "sin" not in calls and "cos" not in calls


_EXAMPLE_KERNELS = sorted(str(p) for p in (_ROOT / "examples/generated").glob("*.py"))


@pytest.mark.parametrize("kernel", ["pip_viv", "pip_dry", "riser_viv", *_EXAMPLE_KERNELS])
def test_jvp_is_the_jacobian_times_the_tangent_block(kernel):
    """The fused tangent product (derive.emit._jvp_body) equals jac(t, y) @ Z and returns
    tr J, for one vector and for a full block, at states in free flight, contact, stick and
    slip (it is printed from the same nonzero entries as jac, but as row sums)."""
    m = load(kernel).module
    n = m.N_STATES
    rng = np.random.default_rng(11)
    J = np.empty((n, n))
    for k in (1, n):
        for _ in range(20):
            y = rng.uniform(-1.5, 1.5, n)
            p = rng.uniform(0.05, 1.5, m.N_PARAMS)
            Z = rng.standard_normal((n, k))
            out = np.full((n, k), np.nan)
            m.jac(0.3, y, p, J)
            trace = m.jvp(0.3, y, p, Z, out)
            np.testing.assert_allclose(out, J @ Z, rtol=1e-12, atol=1e-12 * np.abs(J).max())
            assert trace == pytest.approx(np.trace(J), rel=1e-13, abs=1e-13)

"""generated/ is fresh and reproducible; kernels load, check their inputs and avoid SymPy."""

import subprocess
import sys

import numpy as np
import pytest

from pipsym.kernels import KernelError, available_variants, load


def test_every_variant_is_shipped():
    from pipsym.derive.variants import variant_names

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

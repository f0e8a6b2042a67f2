"""Every user-facing input fuzzed with hypothesis (issue 13, item 5): the parameter builders,
sweep specs (JSON), the command line and model declaration files. Each input either works or
fails with a named pipsym exception carrying a message -- never a numba or zarr traceback, a
hang or a silent NaN. Nothing here integrates: the fuzzed inputs stop at validation."""

from __future__ import annotations

import contextlib
import io
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pipsym import pip
from pipsym import sweep as S
from pipsym.cli import main
from pipsym.kernels import load
from pipsym.pip import params as pip_params
from pipsym.pip.paper.figures import FIGURES
from pipsym.plugins import GENERIC
from pipsym.validation import ParameterError

TOY = Path(__file__).parent / "toy_kernels"
DUFFING = str(TOY / "duffing_forced.py")
FUZZ = settings(max_examples=50, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-20, max_value=20),
    st.integers(min_value=-10**6, max_value=10**6),
    st.sampled_from([0, 0.0, -0.0, 1e-320, 1e308, -1e308, True]),
)
anything = st.one_of(numbers, st.text(max_size=6), st.none(), st.lists(numbers, max_size=3),
                     st.dictionaries(st.text(max_size=3), numbers, max_size=2))
json_values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.floats(allow_nan=False, allow_infinity=False),
              st.integers(min_value=-10**9, max_value=10**9), st.text(max_size=8)),
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.text(max_size=8), inner, max_size=4)),
    max_leaves=12)


def _finite_or_named(build, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            out = build(*args, **kwargs)
        except ParameterError as err:
            assert str(err), "an empty message"
            return None
    return out


# ---------------------------------------------------------------------------------------------
# parameter builders
# ---------------------------------------------------------------------------------------------

BUILDER_KEYS = ("Ur", "mu0", "drive", "gap_ratio", "eccentricity", "St", "R_ir", "A", "eps",
                "Omega_0", "R_0", "nope")


@FUZZ
@given(variant=st.sampled_from(["pip_viv", "pip_dry", "riser_viv", "pip_x", 3]),
       kwargs=st.dictionaries(st.sampled_from(BUILDER_KEYS), anything, max_size=4))
def test_fuzz_paper_groups(variant, kwargs):
    g = _finite_or_named(pip.paper_groups, variant, **kwargs)
    if g is not None:
        assert np.all(np.isfinite(g.to_array()))


@FUZZ
@given(kwargs=st.dictionaries(st.sampled_from(("Ur", "St", "A", "eps", "Omega_lr", "x")),
                              anything, max_size=3))
def test_fuzz_single_riser_groups(kwargs):
    g = _finite_or_named(pip.single_riser_groups, **kwargs)
    if g is not None:
        assert np.all(np.isfinite(g.to_array()))


@FUZZ
@given(key=st.sampled_from(sorted(pip_params.paper_physical())), value=anything)
def test_fuzz_from_physical(key, value):
    si = pip_params.paper_physical()
    si[key] = value
    g = _finite_or_named(pip_params.from_physical, **si)
    if g is not None:
        assert np.all(np.isfinite(g.to_array()))


@FUZZ
@given(params=st.one_of(st.dictionaries(st.sampled_from(("zeta", "beta", "F", "Omega", "x")),
                                        anything, max_size=4),
                        st.lists(numbers, max_size=5), anything))
def test_fuzz_generic_parameters(params):
    p = _finite_or_named(GENERIC.build_params, load(DUFFING), params)
    if p is not None:
        assert p.shape == (4,) and np.all(np.isfinite(p))


# ---------------------------------------------------------------------------------------------
# sweep specs (JSON)
# ---------------------------------------------------------------------------------------------

VALID = S.grid(DUFFING, {"Omega": [0.5, 1.0]}, run=S.RunConfig(transient=1, window=1)).to_dict()
FIELDS = sorted(VALID) + ["bogus"]
RUN_FIELDS = sorted(VALID["run"]) + ["bogus"]


def _spec_or_named(d) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            s = S.Sweep.from_dict(d)
            S.SweepPlan(s)
        except ParameterError as err:
            assert str(err)


@FUZZ
@given(field=st.sampled_from(FIELDS), value=json_values)
def test_fuzz_sweep_spec_fields(field, value):
    d = json.loads(json.dumps(VALID))
    d[field] = value
    _spec_or_named(d)


@FUZZ
@given(field=st.sampled_from(RUN_FIELDS), value=json_values)
def test_fuzz_sweep_spec_run_fields(field, value):
    d = json.loads(json.dumps(VALID))
    d["run"][field] = value
    _spec_or_named(d)


@FUZZ
@given(d=json_values)
def test_fuzz_sweep_spec_documents(d):
    _spec_or_named(d)


# ---------------------------------------------------------------------------------------------
# the command line
# ---------------------------------------------------------------------------------------------

OPTIONS = ["--along", "--values", "--fixed", "--grid", "--variant", "--builder", "--seeds",
           "--directions", "--start", "--transient", "--window", "--poincare", "--dt",
           "--workers", "--spec", "--name"]
TOKENS = st.one_of(st.sampled_from(OPTIONS),
                   st.sampled_from(["drive", "Omega", "Ur=6", "mu0=-1", "1:3:3", "0:1:step=0",
                                    "a:b:c", "1,2", "nan", "inf", "-1", "0", DUFFING, "pip_viv",
                                    "up,down", "sideways", "x=", "=", "1:2", "1e999"]),
                   st.text(max_size=6))


@FUZZ
@given(tokens=st.lists(TOKENS, max_size=8))
def test_fuzz_sweep_command_line(tokens, tmp_path):
    argv = ["sweep", *tokens, "--print-spec", "--store", str(tmp_path / "never.zarr")]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), \
            warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            code = main(argv)
        except SystemExit as exit_:  # argparse: a usage error, printed
            assert exit_.code == 2 and "error:" in err.getvalue()
            return
    assert code in (0, 2)
    if code == 2:
        assert "pipsym sweep: error:" in err.getvalue()
    else:
        assert json.loads(out.getvalue())["variant"]
    assert not (tmp_path / "never.zarr").exists()


@FUZZ
@given(name=st.text(max_size=8).filter(lambda s: s not in FIGURES and not s.startswith("-")))
def test_fuzz_figure_and_case_names(name, tmp_path):
    for cmd in (["figure", name, "--quick", "--out", str(tmp_path)],
                ["simulate", "--case", name, "--quick", "--out", str(tmp_path)]):
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            try:
                code = main(cmd)
            except SystemExit as exit_:
                code = exit_.code
        assert code == 2 and "error" in err.getvalue()


# ---------------------------------------------------------------------------------------------
# model declaration files
# ---------------------------------------------------------------------------------------------

derive = pytest.importorskip("pipsym.derive.modelfile")

PIECES = {
    "T": ["dx**2 / 2", "sp.Matrix([dx, x])", "0", "sp.Symbol('dy')**2", "x * dx**2 / 2",
          "'text'"],
    "U": ["k * x**2 / 2", "k * x**2 / 2 + sp.Symbol('undeclared')", "[x]", "x**3",
          "sp.oo * x"],
    "force": ["F * sp.cos(W * model.t)", "sp.Piecewise((x, x > 0), (0, True))", "None", "x"],
    "event": ["x > 0", "x", "sp.Eq(x, 1)", "'x > 0'"],
    "param": ["k=1.0, F=0.1, W=1.0", "k=Param(1.0, (0.0, None)), F=0.1, W=1.0",
              "k=1.0, F=0.1", "k=float('nan'), F=0.1, W=1.0", "k=1.0, k2=2.0, F=0.1, W=1.0"],
    "coord": ["'x'", "'x y'", "'1x'", "'t'"],
}


def _model_file(choice: dict[str, str]) -> str:
    return (
        "import sympy as sp\n"
        "from pipsym.derive import Model, Param\n"
        "model = Model('fuzzed')\n"
        f"_c = model.coordinate({choice['coord']})\n"
        "x, dx = _c[0], _c[1]\n"
        f"k, F, W = (list(model.parameters({choice['param']})) + [sp.Symbol('W')] * 3)[:3]\n"
        f"model.T = {choice['T']}\n"
        f"model.U = {choice['U']}\n"
        f"model.force(x, {choice['force']})\n"
        f"model.event('g', {choice['event']})\n"
    )


@settings(max_examples=25, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(choice=st.fixed_dictionaries({k: st.sampled_from(v) for k, v in PIECES.items()}))
def test_fuzz_model_declaration_files(choice, tmp_path):
    from pipsym.derive.model import ModelError

    path = tmp_path / "fuzzed_model.py"
    path.write_text(_model_file(choice))
    try:
        definition = derive.load_model(path)
    except ModelError as err:
        assert str(err)
        return
    except Exception as err:  # noqa: BLE001 - the finding is reported by the assertion
        raise AssertionError(f"{type(err).__name__} (not a ModelError) for {choice}: "
                             f"{err}") from err
    assert definition is not None and not math.isnan(float(len(str(definition))))

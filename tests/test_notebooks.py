"""The course notebooks execute without error, each within its 2-minute budget.

Each percent-format source ``notebooks/NN_*.py`` is converted with jupytext and executed with
nbclient in the ``python3`` kernel of this interpreter, with a temporary working directory; a
cell that raises fails the test. Nothing is written to ``notebooks/`` (the committed ``.ipynb``
copies are rendered by ``notebooks/build.py``). A second test checks that each committed
``.ipynb`` still has the code of its source, so a rendered copy cannot silently go stale.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

pytest.importorskip("jupytext")
pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

import nbformat  # noqa: E402

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"


def _load_build():
    spec = importlib.util.spec_from_file_location("_notebooks_build", NOTEBOOKS / "build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    return module


build = _load_build()
SOURCES = build.notebook_sources()


def test_there_are_notebooks():
    assert [p.stem[:2] for p in SOURCES][:4] == ["01", "02", "03", "04"]


@pytest.mark.parametrize("source", SOURCES, ids=[p.stem for p in SOURCES])
def test_notebook_executes(source: Path, tmp_path: Path):
    before = {p: p.stat().st_mtime_ns for p in NOTEBOOKS.glob("*.ipynb")}
    nb, elapsed = build.execute_notebook(source, cwd=tmp_path, timeout=build.DEFAULT_TIMEOUT)
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors, f"{source.name}: {errors[0]['ename']}: {errors[0]['evalue']}"
    assert elapsed <= build.DEFAULT_TIMEOUT
    after = {p: p.stat().st_mtime_ns for p in NOTEBOOKS.glob("*.ipynb")}
    assert before == after, "executing a notebook must not rewrite the committed .ipynb copies"


@pytest.mark.parametrize("source", SOURCES, ids=[p.stem for p in SOURCES])
def test_rendered_copy_matches_source(source: Path):
    rendered = source.with_suffix(".ipynb")
    if not rendered.exists():
        pytest.fail(f"{rendered.name} is missing: run `python notebooks/build.py {source.stem}`")
    want = [(c.cell_type, c.source) for c in build.read_source(source).cells]
    got = [(c.cell_type, c.source) for c in nbformat.read(rendered, as_version=4).cells]
    assert got == want, (f"{rendered.name} is stale (its cells differ from {source.name}): "
                         f"run `python notebooks/build.py {source.stem}`")
    executed = [c for c in nbformat.read(rendered, as_version=4).cells if c.cell_type == "code"]
    assert all(c.get("execution_count") for c in executed), f"{rendered.name} is not executed"

"""The documentation site's sources: every public module has an API page, and the site hooks
(docs/hooks/site.py) and the browser check's verdict (docs/check_browser.py) do what they say.

The strict build itself runs in ``.ci/run`` (``mkdocs build --strict``); these tests are the
fast checks that a module added to the code also reaches the API reference.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import SimpleNamespace

import pytest

yaml = pytest.importorskip("yaml")
pytest.importorskip("mkdocs")

ROOT = Path(__file__).resolve().parent.parent
# Not API pages: the emitted kernels (documented by the kernel contract) and entry points.
NOT_DOCUMENTED = ("pipsym.generated", "pipsym.derive.__main__", "pipsym.__main__")


def _load(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    return module


hooks = _load(ROOT / "docs" / "hooks" / "site.py", "_docs_site_hooks")
roles = _load(ROOT / "docs" / "hooks" / "sphinx_roles.py", "_docs_sphinx_roles")
check_browser = _load(ROOT / "docs" / "check_browser.py", "_docs_check_browser")


def _listed_modules() -> list[str]:
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))
    return [m for ms in config["extra"]["api_reference"].values() for m in ms]


def _public_modules(package: str, folder: Path) -> set[str]:
    """Modules and packages under ``folder`` (read from the file system: nothing is imported)."""
    found = set()
    for path in folder.rglob("*.py"):
        rel = path.relative_to(folder).with_suffix("")
        if not (folder / rel.parent / "__init__.py").is_file():
            continue  # not inside a package
        parts = [p for p in rel.parts if p != "__init__"]
        if not any(p.startswith("_") for p in parts):
            found.add(".".join([package, *parts]))
    return found


def test_every_public_module_has_an_api_page():
    listed = _listed_modules()
    assert len(listed) == len(set(listed)), "a module is listed twice in extra.api_reference"
    public = _public_modules("pipsym", ROOT / "pipsym") | _public_modules("pipsym.derive",
                                                                            ROOT / "derive")
    public = {m for m in public if not m.startswith(NOT_DOCUMENTED)}
    missing = sorted(public - set(listed))
    assert not missing, f"add to extra.api_reference in mkdocs.yml: {missing}"
    gone = sorted(set(listed) - public)
    assert not gone, f"listed in mkdocs.yml but no such module: {gone}"


def test_api_navigation_is_built_from_the_list():
    config = {"extra": {"api_reference": {"Runtime": ["pipsym", "pipsym.kernels"]}},
              "nav": [{"Home": "index.md"}, {"Changelog": "changelog.md"}]}
    hooks.on_config(config)
    assert list(config["nav"][1]) == ["API reference"]  # inserted before the changelog
    api = config["nav"][1]["API reference"]
    assert api[1] == {"Runtime": [{"pipsym": "api/pipsym.md"},
                                  {"pipsym.kernels": "api/pipsym.kernels.md"}]}
    assert "::: pipsym.kernels" in hooks._api_page_text("pipsym.kernels")


def test_notebooks_and_benchmark_tables_join_the_nav_once():
    first = hooks._notebooks()[0].relative_to(ROOT).as_posix()
    nav = [{"Notebooks": ["notebooks/index.md", first]}, {"Benchmarks": ["b.md"]}]
    hooks._add_outside_pages(nav)
    pages = nav[0]["Notebooks"]
    assert pages.count(first) == 1  # listed by hand already: not added twice
    assert len(pages) == 1 + len(hooks._notebooks())
    tables = [next(iter(e.values())) for e in nav[1]["Benchmarks"][1:]]
    assert tables == [p.relative_to(ROOT).as_posix() for p in hooks._benchmark_tables()]


def test_api_source_tree_maps_the_package_dirs():
    tree = hooks._api_source_tree()
    assert (tree / "derive" / "lagrange.py").resolve() == ROOT / "derive" / "lagrange.py"
    assert (tree / "generated").resolve() == ROOT / "generated"
    assert (tree / "kernels.py").resolve() == ROOT / "pipsym" / "kernels.py"


def test_report_links_to_missing_data_become_names():
    page = SimpleNamespace(file=SimpleNamespace(src_uri="figures/report.md"))
    present = {"figures/fig8.png"}
    files = SimpleNamespace(get_file_from_path=lambda p: p if p in present else None)
    text = "[fig9.nc](fig9.nc), [fig8.png](fig8.png), [fig8.nc](fig8.nc)"
    out = hooks.on_page_markdown(text, page, {}, files)
    assert out == "`fig9.nc`, [fig8.png](fig8.png), `fig8.nc`"
    present.add("figures/fig9.nc")
    assert hooks.on_page_markdown(text, page, {}, files).startswith("[fig9.nc](fig9.nc)")
    other = SimpleNamespace(file=SimpleNamespace(src_uri="model.md"))
    assert hooks.on_page_markdown(text, other, {}, files) == text


def test_reproduction_page_shows_every_committed_figure():
    page = SimpleNamespace(file=SimpleNamespace(src_uri="reproduction.md"))
    text = (ROOT / "docs" / "reproduction.md").read_text(encoding="utf-8")
    out = hooks.on_page_markdown(text, page, {}, SimpleNamespace())
    for png in (ROOT / "docs" / "figures").glob("*.png"):
        assert f"](figures/{png.name})" in out, png.name
    shown_by_hand = "![x](figures/fig8.png)"
    out = hooks.on_page_markdown(shown_by_hand, page, {}, SimpleNamespace())
    assert out.count("figures/fig8.png") == 1 and "figures/fig5.png" in out


def test_math_pages_get_mathjax_and_notebook_loaders_are_redirected(monkeypatch):
    monkeypatch.setattr(hooks, "_mathjax_source", lambda: Path("/usr/share/javascript/mathjax"))
    page = SimpleNamespace(url="notebooks/01_derivation/", file=None)
    html = f'<head></head><script src="{hooks.MATHJAX_PLACEHOLDER}"></script>'
    out = hooks.on_post_page(html, page, {})
    assert f'src="../../{hooks.MATHJAX_SITE_DIR}/MathJax.js?config=' in out
    md_page = SimpleNamespace(url="model/", file=None)
    out = hooks.on_post_page('<head></head><span class="arithmatex">\\(x\\)</span>', md_page, {})
    assert out.count("MathJax.js") == 1 and out.index("MathJax.js") < out.index("</head>")
    plain = "<head></head><p>no math</p>"
    assert hooks.on_post_page(plain, md_page, {}) == plain
    monkeypatch.setattr(hooks, "_mathjax_source", lambda: None)
    assert hooks.MATHJAX_CDN in hooks.on_post_page(html, page, {})


def test_browser_verdict():
    good = {"mathjax": True, "math_sources": 3, "math_rendered": 3, "math_errors": 0,
            "raw_display_delimiters": 0, "images": 2, "images_loaded": 2, "broken_images": []}
    assert check_browser.verdict(good) == []
    bad = dict(good, math_rendered=1, broken_images=["x.png"], raw_display_delimiters=2,
               escaped_sources=1)
    problems = check_browser.verdict(bad)
    assert len(problems) == 4 and "1 of 3" in problems[0] and "&amp;" in problems[1]
    assert check_browser.verdict(dict(good, mathjax=False)) == ["MathJax did not load"]
    assert check_browser.verdict({"error": "no measurements"}) == ["no measurements"]


def test_sphinx_roles_become_cross_references(tmp_path):
    griffe = pytest.importorskip("griffe")
    pkg = tmp_path / "rolepkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text('"""See :mod:`~rolepkg.sub` and :func:`rolepkg.sub.f`."""\n')
    (pkg / "sub.py").write_text(
        '"""Sub."""\n\n\ndef f():\n    """Calls :func:`g`, :func:`_h`, :class:`C`, '
        ':func:`numpy.fft.rfft` and :func:`missing`."""\n\n\ndef g():\n    """G."""\n\n\n'
        'def _h():\n    """H."""\n\n\nclass C:\n    """C; :meth:`m`."""\n\n'
        '    def m(self):\n        """M."""\n')
    mod = griffe.load("rolepkg", search_paths=[str(tmp_path)],
                      extensions=griffe.load_extensions(roles.SphinxRoles))
    assert mod.docstring.value == "See [`sub`][rolepkg.sub] and [`rolepkg.sub.f`][rolepkg.sub.f]."
    assert mod["sub.f"].docstring.value == (
        "Calls [`g`][rolepkg.sub.g], `_h`, [`C`][rolepkg.sub.C], `numpy.fft.rfft` and "
        "[`missing`][missing].")
    assert mod["sub.C"].docstring.value == "C; [`m`][rolepkg.sub.C.m]."

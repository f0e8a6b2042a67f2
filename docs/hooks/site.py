"""MkDocs hooks of the pipsym site: API pages from a list, notebooks and benchmark figures
from their own folders, and MathJax served locally when a copy is installed.

Loaded by ``mkdocs.yml`` (``hooks: [docs/hooks/site.py]``); nothing here is part of the
``pipsym`` package.

- **API reference.** ``extra.api_reference`` in ``mkdocs.yml`` maps a section title to a list
  of module names. For each module a page ``api/<module>.md`` holding the mkdocstrings
  directive ``::: <module>`` is generated in memory, and an "API reference" section is added to
  the navigation (before the changelog). A new module is one line in ``mkdocs.yml``.
- **Files from outside ``docs/``.** The benchmarks' README (the "Benchmarks" page, its relative
  links to ``results/`` intact), the executed notebooks (``notebooks/NN_*.ipynb``, rendered
  from their stored outputs by mkdocs-jupyter: nothing is executed at build time), the notebooks'
  README (as ``notebooks/index.md``) and the figures and tables of ``benchmarks/results/`` are
  added to the site under the same paths, so they are never copied into ``docs/`` by hand; each
  notebook and each table of results gets a navigation entry ("Notebooks", "Benchmarks").
- **MathJax.** Markdown pages write math with ``pymdownx.arithmatex`` in its generic mode
  (``\\(...\\)`` in HTML-escaped text: its script-tag mode would leave ``&amp;`` inside
  the TeX of aligned equations); notebook pages carry nbconvert's MathJax 2 loader. Every
  page loads the same MathJax 2.7: a local copy when one is installed (Debian's ``libjs-mathjax`` in
  ``/usr/share/javascript/mathjax``, copied to ``assets/mathjax/`` of the site, so the site
  works offline), otherwise the public CDN.
"""

from __future__ import annotations

import logging
import posixpath
import re
import shutil
from pathlib import Path

from mkdocs.plugins import event_priority
from mkdocs.structure.files import File, Files
from mkdocs.utils import get_relative_url

log = logging.getLogger("mkdocs.hooks.pipsym")

ROOT = Path(__file__).resolve().parents[2]
API_NAV_TITLE = "API reference"
NOTEBOOK_GLOB = "[0-9][0-9]_*.ipynb"
API_SOURCE_TREE = ".cache/api-src"
PACKAGE_DIRS = {"derive": "derive", "generated": "generated"}  # pyproject's package-dir

MATHJAX_CONFIG = "TeX-AMS_CHTML-full,Safe"
MATHJAX_CDN = f"https://cdnjs.cloudflare.com/ajax/libs/mathjax/2.7.7/latest.js?config={MATHJAX_CONFIG}"
MATHJAX_SITE_DIR = "assets/mathjax"
MATHJAX_PLACEHOLDER = "mathjax-url-set-by-docs-hooks"  # mkdocs-jupyter's custom_mathjax_url
MATHJAX_LOCAL_SOURCES = (Path("/usr/share/javascript/mathjax"),)
# The parts of MathJax 2 that the TeX-AMS_CHTML-full configuration loads.
MATHJAX_PARTS = ("MathJax.js", f"config/{MATHJAX_CONFIG.split(',')[0]}.js", "config/local",
                 "extensions", "jax/input/TeX", "jax/output/CommonHTML", "jax/element",
                 "localization/en", "fonts/HTML-CSS/TeX/woff")
# arithmatex's generic output: \\(...\\) and \\[...\\] inside elements of class "arithmatex";
# MathJax typesets only those (a "$" elsewhere in the text stays a dollar sign).
MATHJAX_INLINE_CONFIG = r"""<script type="text/x-mathjax-config">
MathJax.Hub.Config({
  tex2jax: {inlineMath: [["\\(", "\\)"]], displayMath: [["\\[", "\\]"]],
            processEscapes: false, ignoreClass: ".*|", processClass: "arithmatex"},
  messageStyle: "none"
});
</script>"""


def _api_source_tree() -> Path:
    """A tree in which ``pipsym/derive`` and ``pipsym/generated`` are where Python imports them.

    The package maps ``derive/`` to ``pipsym.derive`` and ``generated/`` to ``pipsym.generated``
    (setuptools ``package-dir``); griffe reads the file system and does not follow that mapping,
    so mkdocstrings reads a tree of symbolic links instead (``.cache/api-src``, rebuilt per
    build; ``mkdocs.yml`` points the Python handler's ``paths`` at it).
    """
    tree = ROOT / API_SOURCE_TREE / "pipsym"
    if tree.parent.exists():
        shutil.rmtree(tree.parent)
    tree.mkdir(parents=True)
    for child in (ROOT / "pipsym").iterdir():
        if child.name != "__pycache__":
            (tree / child.name).symlink_to(child)
    for name, folder in PACKAGE_DIRS.items():
        (tree / name).symlink_to(ROOT / folder)
    return tree


def _api_pages(config) -> dict[str, list[str]]:
    sections = config["extra"].get("api_reference") or {}
    return {title: list(modules) for title, modules in sections.items()}


def api_page_path(module: str) -> str:
    """The site path of the generated API page of ``module``."""
    return f"api/{module}.md"


def _api_page_text(module: str) -> str:
    return f"::: {module}\n"  # the root heading (level 1) is the page title


def _benchmark_tables() -> list[Path]:
    return sorted((ROOT / "benchmarks" / "results").glob("*.md"))


def _title(path: Path) -> str:
    first = path.read_text(encoding="utf-8").lstrip().splitlines()[0]
    return first.lstrip("#").strip() if first.startswith("#") else path.stem


def _notebooks() -> list[Path]:
    return sorted((ROOT / "notebooks").glob(NOTEBOOK_GLOB))


def _nav_path(entry) -> str:
    return next(iter(entry.values())) if isinstance(entry, dict) else entry


def _extend_section(nav: list, section: str, entries: list) -> None:
    """Append ``entries`` to the nav section ``section``, skipping pages already listed."""
    for item in nav:
        if isinstance(item, dict) and isinstance(item.get(section), list):
            listed = {_nav_path(e) for e in item[section]}
            item[section] += [e for e in entries if _nav_path(e) not in listed]
            return


def _add_outside_pages(nav: list) -> None:
    """Append every ``benchmarks/results/*.md`` (titled by its H1) to "Benchmarks" and every
    executed notebook (titled by mkdocs-jupyter from its first heading) to "Notebooks"."""
    tables = _benchmark_tables()
    titles = [_title(p) for p in tables]
    titles = [f"{t} ({p.stem})" if titles.count(t) > 1 else t
              for t, p in zip(titles, tables, strict=True)]  # tell equal headings apart
    _extend_section(nav, "Benchmarks", [{t: p.relative_to(ROOT).as_posix()}
                                        for t, p in zip(titles, tables, strict=True)])
    _extend_section(nav, "Notebooks", [p.relative_to(ROOT).as_posix() for p in _notebooks()])


@event_priority(100)  # before mkdocstrings reads its paths
def on_config(config):
    """Add the "API reference" section (from ``extra.api_reference``), the benchmark tables and
    the notebooks to the navigation."""
    _api_source_tree()
    _add_outside_pages(config["nav"])
    sections = _api_pages(config)
    if not sections:
        return config
    api_nav = [{"Overview": "api/index.md"}]
    api_nav += [{title: [{m: api_page_path(m)} for m in modules]}
                for title, modules in sections.items()]
    nav = config["nav"]
    at = next((i for i, item in enumerate(nav) if "Changelog" in item), len(nav))
    nav.insert(at, {API_NAV_TITLE: api_nav})
    return config


@event_priority(100)  # before mkdocs-jupyter, which converts the .ipynb files it finds
def on_files(files: Files, config) -> Files:
    """Generate the API pages; add the notebooks, their README and the benchmark figures."""
    modules = [m for ms in _api_pages(config).values() for m in ms]
    for module in modules:
        files.append(File.generated(config, api_page_path(module), content=_api_page_text(module)))
    if modules and files.get_file_from_path("api/index.md") is None:
        raise ValueError("docs/api/index.md is missing (the API reference overview)")

    notebooks = ROOT / "notebooks"
    outside = _notebooks() + [ROOT / "benchmarks" / "README.md"]
    outside += sorted((ROOT / "benchmarks" / "results").glob("*.png"))
    outside += _benchmark_tables()
    for path in outside:
        # A real File rooted at the repository (mkdocs-jupyter wraps it and needs its src_dir).
        files.append(File(path.relative_to(ROOT).as_posix(), src_dir=str(ROOT),
                          dest_dir=config["site_dir"],
                          use_directory_urls=config["use_directory_urls"]))
    readme = (notebooks / "README.md").read_text(encoding="utf-8")
    files.append(File.generated(config, "notebooks/index.md", content=readme))
    return files


REPRODUCTION_PAGE = "reproduction.md"


def _figures_not_shown(markdown: str) -> list[str]:
    """The committed figures of the full run (``docs/figures/*.png``) the markdown does not show."""
    return [p.name for p in sorted((ROOT / "docs" / "figures").glob("*.png"))
            if f"figures/{p.name}" not in markdown]


def on_page_markdown(markdown: str, page, config, files: Files) -> str:
    """The reproduction page shows every figure of the run; the report names data it lacks.

    Figures that ``reproduction.md`` does not place itself (a figure added to the run later)
    are appended to it, so that the page always shows every figure in ``docs/figures/``.

    In the committed reproduction report, links to run data that is not kept become names.

    ``pipsym reproduce`` links each figure's NetCDF data (``figN.nc``, a few MB each) from
    ``report.md``; ``docs/figures/`` keeps the figures and the report of a full run but not the
    data, so those links would be broken. They become the file names, in code style.
    """
    if page.file.src_uri == REPRODUCTION_PAGE:
        missing = _figures_not_shown(markdown)
        if missing:
            markdown += "\n## More figures of the run\n\n" + "\n".join(
                f"![{name}](figures/{name})" for name in missing) + "\n"
        return markdown
    if not page.file.src_uri.startswith("figures/"):
        return markdown

    def name_if_missing(match: re.Match) -> str:
        target = posixpath.join(posixpath.dirname(page.file.src_uri), match.group(2))
        return match.group(0) if files.get_file_from_path(target) else f"`{match.group(1)}`"

    return re.sub(r"\[([^\]]+)\]\(([^)\s]+\.nc)\)", name_if_missing, markdown)


def _mathjax_source() -> Path | None:
    return next((p for p in MATHJAX_LOCAL_SOURCES if (p / "MathJax.js").is_file()), None)


def _mathjax_url(page) -> str:
    if _mathjax_source() is None:
        return MATHJAX_CDN
    rel = get_relative_url(f"{MATHJAX_SITE_DIR}/MathJax.js", page.url)
    return f"{rel}?config={MATHJAX_CONFIG}"


def on_post_page(output: str, page, config) -> str:
    """Load MathJax on every page that has math: the local copy if installed, else the CDN."""
    url = _mathjax_url(page)
    if MATHJAX_PLACEHOLDER in output:  # a notebook page: nbconvert's loader, pointed at ours
        return output.replace(MATHJAX_PLACEHOLDER, url)
    if 'class="arithmatex"' not in output:
        return output
    tags = f'{MATHJAX_INLINE_CONFIG}\n<script src="{url}"></script>\n'
    return output.replace("</head>", tags + "</head>", 1)


def on_post_build(config) -> None:
    """Copy the parts of a local MathJax 2 that the site uses to ``assets/mathjax``."""
    source = _mathjax_source()
    if source is None:
        log.info("no local MathJax (apt-get install libjs-mathjax): pages load it from the CDN")
        return
    target = Path(config["site_dir"]) / MATHJAX_SITE_DIR
    for part in MATHJAX_PARTS:
        src = source / part
        if src.is_dir():
            shutil.copytree(src, target / part, dirs_exist_ok=True)
        elif src.is_file():
            (target / part).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, target / part)

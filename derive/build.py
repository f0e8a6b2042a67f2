"""Regenerate the committed kernels from their model definitions, or check that they are fresh.

Three sets of kernels are committed, each stamped with the hashes of its definition and of the
generator, each with its lane module in ``lanes/`` (:mod:`derive.emit_lanes`):

* ``generated/`` -- the registered PIP variants (:mod:`derive.models.variants`), emitted in
  parallel worker processes (SymPy is single-threaded);
* ``examples/generated/`` -- the declared example models ``examples/*.py``;
* ``tests/models/generated/`` -- the declared test models ``tests/models/*.py``.

``pipsym derive`` calls :func:`derive_all`; ``pipsym derive --check`` calls :func:`check_all`;
``pipsym derive --model FILE --out DIR`` calls :func:`derive_files`. The model folders exist in a
source checkout only; an installed package checks ``generated/`` alone.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from .emit import generator_hash, read_stamp
from .emit_lanes import LANES_DIR, lanes_path, lanes_stale, render_sources
from .modelfile import load_model
from .models.variants import build_variant, variant_names

__all__ = ["GENERATED_DIR", "MODEL_FOLDERS", "check_all", "check_files", "derive_all",
           "derive_files", "model_files", "render_all"]

# derive/ and generated/ are siblings both in the source tree and installed (pipsym/derive,
# pipsym/generated).
GENERATED_DIR = Path(__file__).resolve().parent.parent / "generated"
_ROOT = GENERATED_DIR.parent
# (folder of model files, folder of their committed kernels)
MODEL_FOLDERS = tuple((_ROOT / d, _ROOT / d / "generated") for d in ("examples", "tests/models"))


def _render(name: str) -> tuple[str, tuple[str, str]]:
    return name, render_sources(build_variant(name))


def render_all(names: Iterable[str] | None = None,
               jobs: int | None = None) -> dict[str, tuple[str, str]]:
    """Source texts of each variant's kernel module and lane module, by name."""
    names = list(names) if names is not None else variant_names()
    for n in names:  # fail fast, before starting workers, on an unknown name
        if n not in variant_names():
            build_variant(n)
    jobs = jobs or min(len(names), os.cpu_count() or 1)
    if jobs <= 1 or len(names) <= 1:
        return dict(map(_render, names))
    # Longest first, so the pool finishes together.
    order = sorted(names, key=lambda n: n.startswith("riser"))
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        rendered = dict(pool.map(_render, order))
    return {n: rendered[n] for n in names}


def model_files(folder: str | Path) -> list[Path]:
    """The model files of a folder: ``*.py`` except private (``_*``) modules."""
    return sorted(p for p in Path(folder).glob("*.py") if not p.name.startswith("_"))


def _write(out: Path, name: str, sources: tuple[str, str], verbose: bool) -> list[Path]:
    """Write a kernel module and its lane module (``lanes/<name>.py``)."""
    path = out / f"{name}.py"
    paths = [path, lanes_path(path)]
    paths[1].parent.mkdir(exist_ok=True)
    for target, src in zip(paths, sources, strict=True):
        target.write_text(src, encoding="utf-8")
        if verbose:
            print(f"wrote {target} ({len(src.splitlines())} lines)")
    return paths


def _differs(path: Path, sources: tuple[str, str]) -> bool:
    """Whether the kernel at ``path`` or its lane module differs from ``sources``."""
    return any(not p.is_file() or p.read_text(encoding="utf-8") != src
               for p, src in zip((path, lanes_path(path)), sources, strict=True))


def derive_files(models: Iterable[str | Path], out_dir: str | Path,
                 verbose: bool = True) -> list[Path]:
    """Derive model files (``pipsym derive --model FILE --out DIR``) into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for source in models:
        model = load_model(source)
        written += _write(out, model.name, render_sources(model), verbose)
    return written


def derive_all(out_dir: str | Path | None = None, names: Iterable[str] | None = None,
               jobs: int | None = None, verbose: bool = True) -> list[Path]:
    """Write every variant's kernel module into ``out_dir`` (default: ``generated/``).

    Without ``out_dir`` and ``names`` the example and test models are regenerated too.
    """
    out = Path(out_dir) if out_dir is not None else GENERATED_DIR
    out.mkdir(parents=True, exist_ok=True)
    init = out / "__init__.py"
    if not init.exists():
        init.write_text('"""Generated kernel modules (do not edit; run `pipsym derive`)."""\n')
    lanes_init = out / LANES_DIR / "__init__.py"
    if not lanes_init.exists():
        lanes_init.parent.mkdir(exist_ok=True)
        lanes_init.write_text('"""Generated lane modules (do not edit; run `pipsym derive`)."""\n')
    start = time.perf_counter()
    written = [p for name, src in render_all(names, jobs).items()
               for p in _write(out, name, src, verbose)]
    if out_dir is None and names is None:
        for folder, kernels in MODEL_FOLDERS:
            if folder.is_dir():
                written += derive_files(model_files(folder), kernels, verbose)
    if verbose:
        print(f"derived {len(written)} kernels in {time.perf_counter() - start:.1f} s")
    return written


def _stale(path: Path, fingerprint: str, gen: str) -> str | None:
    """Why the kernel at ``path`` is stale, or None."""
    if not path.is_file():
        return f"{path} (missing)"
    stamp = read_stamp(path.read_text(encoding="utf-8"))
    if stamp["model"] != fingerprint:
        return f"{path} (the model definition changed)"
    if stamp["generator"] != gen:
        return f"{path} (the generator changed)"
    if stamp["body"] != stamp["actual_body"]:
        return f"{path} (edited by hand)"
    return lanes_stale(path, fingerprint)


def _strays(out: Path, names: Iterable[str]) -> list[str]:
    known = {f"{n}.py" for n in names} | {"__init__.py"}
    return [f"{p} (no model defines it)" for folder in (out, out / LANES_DIR)
            for p in sorted(folder.glob("*.py")) if p.name not in known]


def check_files(models: Iterable[str | Path], out_dir: str | Path, full: bool = False,
                strays: bool = False) -> list[str]:
    """The stale kernels of model files in ``out_dir`` (see :func:`check_all`)."""
    out, gen = Path(out_dir), generator_hash()
    stale, names = [], []
    for source in models:
        model = load_model(source)
        names.append(model.name)
        path = out / f"{model.name}.py"
        reason = _stale(path, model.fingerprint(), gen)
        if reason is None and full and _differs(path, render_sources(model)):
            reason = f"{path} (differs from a fresh derivation)"
        if reason:
            stale.append(reason)
    return stale + (_strays(out, names) if strays else [])


def check_all(out_dir: str | Path | None = None, jobs: int | None = None,
              full: bool = False) -> list[str]:
    """The files in ``out_dir`` that are stale (an empty list when all are fresh).

    A file is stale when it is missing, when the model-definition hash or the generator hash in
    its header differs from the current definition and generator, or when its code no longer
    matches the body hash of its header (a hand edit). With ``full=True`` every module is also
    regenerated and compared byte for byte. Without ``out_dir`` the example and test models'
    kernels are checked too.
    """
    out = Path(out_dir) if out_dir is not None else GENERATED_DIR
    gen = generator_hash()
    stale = [r for n in variant_names()
             if (r := _stale(out / f"{n}.py", build_variant(n).fingerprint(), gen))]
    if full and not stale:
        for name, src in render_all(None, jobs).items():
            path = out / f"{name}.py"
            if _differs(path, src):
                stale.append(f"{path} (differs from a fresh derivation)")
    stale += _strays(out, variant_names())
    if out_dir is None:
        for folder, kernels in MODEL_FOLDERS:
            if folder.is_dir():
                stale += check_files(model_files(folder), kernels, full=full, strays=True)
    return stale

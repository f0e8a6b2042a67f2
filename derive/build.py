"""Regenerate ``generated/`` from the model definitions, or check that it is up to date.

``pipsym derive`` calls :func:`derive_all`; ``pipsym derive --check`` calls :func:`check_all`.
The variants are emitted in parallel worker processes (SymPy is single-threaded).
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from .emit import generator_hash, kernel_source, read_stamp
from .models.variants import build_variant, variant_names

__all__ = ["GENERATED_DIR", "check_all", "derive_all", "render_all"]

# derive/ and generated/ are siblings both in the source tree and installed (pipsym/derive,
# pipsym/generated).
GENERATED_DIR = Path(__file__).resolve().parent.parent / "generated"


def _render(name: str) -> tuple[str, str]:
    return name, kernel_source(build_variant(name))


def render_all(names: Iterable[str] | None = None, jobs: int | None = None) -> dict[str, str]:
    """Source text of each variant's kernel module, by name."""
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


def derive_all(out_dir: str | Path | None = None, names: Iterable[str] | None = None,
               jobs: int | None = None, verbose: bool = True) -> list[Path]:
    """Write every variant's kernel module into ``out_dir`` (default: ``generated/``)."""
    out = Path(out_dir) if out_dir is not None else GENERATED_DIR
    out.mkdir(parents=True, exist_ok=True)
    init = out / "__init__.py"
    if not init.exists():
        init.write_text('"""Generated kernel modules (do not edit; run `pipsym derive`)."""\n')
    start = time.perf_counter()
    written = []
    for name, src in render_all(names, jobs).items():
        path = out / f"{name}.py"
        path.write_text(src, encoding="utf-8")
        written.append(path)
        if verbose:
            print(f"wrote {path} ({len(src.splitlines())} lines)")
    if verbose:
        print(f"derived {len(written)} variants in {time.perf_counter() - start:.1f} s")
    return written


def check_all(out_dir: str | Path | None = None, jobs: int | None = None,
              full: bool = False) -> list[str]:
    """The files in ``out_dir`` that are stale (an empty list when all are fresh).

    A file is stale when it is missing, when the model-definition hash or the generator hash in
    its header differs from the current definition and generator, or when its code no longer
    matches the body hash of its header (a hand edit). With ``full=True`` every module is also
    regenerated and compared byte for byte.
    """
    out = Path(out_dir) if out_dir is not None else GENERATED_DIR
    stale = []
    gen = generator_hash()
    for name in variant_names():
        path = out / f"{name}.py"
        if not path.is_file():
            stale.append(f"{path} (missing)")
            continue
        stamp = read_stamp(path.read_text(encoding="utf-8"))
        if stamp["model"] != build_variant(name).fingerprint():
            stale.append(f"{path} (the model definition changed)")
        elif stamp["generator"] != gen:
            stale.append(f"{path} (the generator changed)")
        elif stamp["body"] != stamp["actual_body"]:
            stale.append(f"{path} (edited by hand)")
    if full and not stale:
        for name, src in render_all(None, jobs).items():
            path = out / f"{name}.py"
            if path.read_text(encoding="utf-8") != src:
                stale.append(f"{path} (differs from a fresh derivation)")
    known = {f"{n}.py" for n in variant_names()} | {"__init__.py"}
    for path in sorted(out.glob("*.py")):
        if path.name not in known:
            stale.append(f"{path} (no variant defines it)")
    return stale

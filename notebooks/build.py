"""Render the course notebooks: jupytext percent sources -> executed ``.ipynb`` copies.

The ``NN_*.py`` files next to this script are the source of truth (plain text, reviewable
diffs). This script converts each to a notebook with jupytext, executes it with nbclient in the
``python3`` kernel (the Python that runs this script; see README.md) and writes
``NN_*.ipynb`` beside it, outputs included, for reading on a code host.

    python notebooks/build.py                 # all notebooks
    python notebooks/build.py 02 04_codegen   # a selection (by prefix or stem)
    python notebooks/build.py --check         # execute only, write nothing (as the tests do)

Each notebook must finish within ``--timeout`` seconds (120 by default), kernel start included.
``tests/test_notebooks.py`` imports :func:`execute_notebook` from here, so CI and this script
execute the notebooks the same way.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import jupytext
import nbformat
from nbclient import NotebookClient

HERE = Path(__file__).resolve().parent
KERNEL_NAME = "python3"
DEFAULT_TIMEOUT = 120.0


def notebook_sources(selection: list[str] | None = None) -> list[Path]:
    """The percent-format sources ``NN_*.py``, sorted; optionally only those matching a prefix."""
    sources = sorted(HERE.glob("[0-9][0-9]_*.py"))
    if selection:
        sources = [p for p in sources if any(p.stem.startswith(s) for s in selection)]
    return sources


def read_source(path: str | Path) -> nbformat.NotebookNode:
    """A percent-format source as an (unexecuted) notebook with the ``python3`` kernelspec."""
    nb = jupytext.read(path, fmt="py:percent")
    nb.metadata["kernelspec"] = {
        "display_name": "Python 3 (ipykernel)",
        "language": "python",
        "name": KERNEL_NAME,
    }
    nb.metadata.setdefault("language_info", {"name": "python"})
    return nb


def execute_notebook(
    path: str | Path, cwd: str | Path | None = None, timeout: float = DEFAULT_TIMEOUT
) -> tuple[nbformat.NotebookNode, float]:
    """Execute a percent-format source; return the executed notebook and its wall time in s.

    ``cwd`` is the kernel's working directory (default: the notebooks folder). The whole
    notebook, kernel start included, must finish within ``timeout`` seconds: each cell gets the
    time that is left. Raises ``nbclient.exceptions.CellExecutionError`` on the first cell that
    errors and ``TimeoutError`` when the budget is spent.
    """
    path = Path(path)
    nb = read_source(path)
    start = time.monotonic()
    deadline = start + timeout

    def remaining(cell) -> int:
        left = deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError(f"{path.name}: over the budget of {timeout:.0f} s")
        return max(1, int(left))

    # jupyter_client starts the "python3" kernel with the interpreter that runs us (it maps
    # "python" in the kernelspec's argv to sys.executable); make PATH agree for subprocesses.
    env_path = os.environ.get("PATH", "")
    bindir = str(Path(sys.executable).parent)
    os.environ["PATH"] = bindir + os.pathsep + env_path
    try:
        client = NotebookClient(
            nb,
            timeout=int(timeout),
            timeout_func=remaining,
            kernel_name=KERNEL_NAME,
            resources={"metadata": {"path": str(cwd or HERE)}},
            record_timing=False,
        )
        client.execute()
    finally:
        os.environ["PATH"] = env_path
    elapsed = time.monotonic() - start
    if elapsed > timeout:
        raise TimeoutError(f"{path.name}: took {elapsed:.1f} s, over the budget of {timeout:.0f} s")
    return nb, elapsed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("only", nargs="*", help="notebook prefixes or stems (default: all)")
    parser.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT,
                        help="seconds per notebook (default 120)")
    parser.add_argument("--check", action="store_true",
                        help="execute without writing the .ipynb copies")
    args = parser.parse_args(argv)
    sources = notebook_sources(args.only)
    if not sources:
        print(f"no notebook matches {args.only}", file=sys.stderr)
        return 2
    failed = 0
    for src in sources:
        try:
            nb, elapsed = execute_notebook(src, timeout=args.timeout)
        except Exception as err:  # report every notebook, fail at the end
            failed += 1
            print(f"FAILED {src.name}: {type(err).__name__}: {str(err)[-2000:]}", file=sys.stderr)
            continue
        if args.check:
            print(f"ok     {src.name}  {elapsed:6.1f} s")
        else:
            out = src.with_suffix(".ipynb")
            nbformat.write(nb, out)
            print(f"wrote  {out.name}  {elapsed:6.1f} s")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

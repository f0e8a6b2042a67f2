"""The numba cache key of the compiled driver follows every compiled source of the package.

numba invalidates a cached function only when its own source file changes; the driver calls
helpers in other files of pipsym.integrate. Its name therefore carries a content hash of the
package (pipsym.integrate.driver.SOURCE_HASH). Here a copy of the package in a temporary
folder is run in fresh processes: a run with the tree unchanged loads the cached driver, and
after editing a helper in another file than driver.py (the trapezoidal time average in
observers.py, doubled) the next run recompiles and returns the new result. (The copy takes
the package's in-tree numba cache along, so that usually only the edited tree compiles.)
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pipsym.integrate

TESTS = Path(__file__).resolve().parent

RUN = textwrap.dedent("""
    import json, sys
    sys.path[:0] = [{tmp!r}, {tests!r}]
    import integrate_copy as ic
    from toy_kernels import harmonic
    r = ic.integrate(harmonic, [1.0, 0.0], [1.0], (0.0, 1.0), method="rk4", dt=0.01,
                     max_samples=0)
    st = ic.driver(False).stats
    print(json.dumps({{"mean_energy": float(r.out_mean[0]), "hash": ic.SOURCE_HASH,
                      "hits": sum(st.cache_hits.values()),
                      "misses": sum(st.cache_misses.values())}}))
""")

EDIT = ("A[STAT_INTEGRAL, c] += half_dt * (A[STAT_LAST, c] + x)",
        "A[STAT_INTEGRAL, c] += 2.0 * half_dt * (A[STAT_LAST, c] + x)")


def _run(tmp: Path) -> dict:
    out = subprocess.run([sys.executable, "-c", RUN.format(tmp=str(tmp), tests=str(TESTS))],
                         capture_output=True, text=True, env={**os.environ}, timeout=600)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_editing_a_helper_in_another_file_recompiles_the_cached_driver(tmp_path):
    pipsym.integrate.driver(False)  # compiled or loaded: in the cache now
    pkg = tmp_path / "integrate_copy"
    shutil.copytree(Path(pipsym.integrate.__file__).parent, pkg)  # keeps the mtimes
    first = _run(tmp_path)
    assert first["misses"] + first["hits"] == 1  # loaded, or compiled (another cache dir)
    assert abs(first["mean_energy"] - 0.5) < 1e-9  # harmonic energy x0^2 / 2, conserved
    again = _run(tmp_path)
    assert again["hits"] == 1 and again["misses"] == 0  # nothing changed: loaded
    assert again["mean_energy"] == first["mean_energy"]
    obs = pkg / "observers.py"
    src = obs.read_text()
    assert src.count(EDIT[0]) == 1
    obs.write_text(src.replace(*EDIT))
    edited = _run(tmp_path)
    assert edited["hash"] != first["hash"]
    assert edited["misses"] == 1 and edited["hits"] == 0  # recompiled
    assert abs(edited["mean_energy"] - 2 * first["mean_energy"]) < 1e-9  # the new helper

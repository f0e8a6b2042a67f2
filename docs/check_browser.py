"""Check the built documentation site in a real browser: equations typeset, figures loaded.

Builds the site (``mkdocs build --strict``, unless ``--no-build``), serves ``site/`` on a
loopback port and opens pages in headless Chromium (Debian: ``apt-get install chromium``; for an
offline site also ``libjs-mathjax``, which the build copies into the site). For every page it

- waits until MathJax has typeset the page (its startup "End" hook, then its queue), and
  counts the TeX sources (``<script type="math/tex...">``: arithmatex's on Markdown pages,
  those MathJax's tex2jax made from ``$...$`` on notebook pages) against the typeset
  CommonHTML elements (``.MathJax_CHTML``), MathJax errors, TeX sources that still hold HTML
  entities (``&amp;`` typesets as "amp;"), and ``$$`` left in the visible text;
- checks that every figure of the page's content has loaded (``complete`` and
  ``naturalWidth > 0``);
- saves a screenshot to ``--out`` (default ``out/browser-check/``).

The measurements are taken by a small script that the check's own HTTP server adds to each HTML
page it serves (the built site is not changed); the script writes them as JSON into the page,
and Chromium's ``--dump-dom`` returns the page. Exit status 0 when every page passes, 1 if not.

    python docs/check_browser.py                       # build, check the default pages
    python docs/check_browser.py --no-build model/ notebooks/02_forces/

Not part of the main CI (it needs Chromium and takes ~30 s); see README.md.
"""

from __future__ import annotations

import argparse
import functools
import http.server
import io
import json
import re
import shutil
import subprocess
import sys
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_PAGES = ("model/", "notebooks/01_derivation/", "notebooks/05_simulations/",
                 "notebooks/07_stability_and_chaos/", "stability/",
                 "reproduction/")
MARKER = "pipsym-browser-check"
BROWSERS = ("chromium", "chromium-browser", "google-chrome")

# Runs in the page: after MathJax's startup typeset (or at load when the page has no MathJax),
# measure math and figures and write the numbers into <pre id=MARKER>.
PROBE = """<script>
(function () {
  function report() {
    var content = document.querySelector('.md-content') || document.body;
    var imgs = Array.prototype.slice.call(content.querySelectorAll('img'));
    var broken = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });
    var text = content.innerText || '';
    var res = {
      mathjax: typeof MathJax !== 'undefined' && !!MathJax.Hub,
      math_sources: content.querySelectorAll('script[type^="math/tex"]').length,
      math_rendered: content.querySelectorAll('.MathJax_CHTML').length,
      math_errors: content.querySelectorAll('.mjx-merror, .MathJax_Error').length,
      escaped_sources: Array.prototype.filter.call(
        content.querySelectorAll('script[type^="math/tex"]'),
        function (s) { return /&(amp|lt|gt);/.test(s.textContent); }).length,
      raw_display_delimiters: (text.match(/\\$\\$/g) || []).length,
      images: imgs.length,
      images_loaded: imgs.length - broken.length,
      broken_images: broken.map(function (i) { return i.src.slice(0, 100); })
    };
    var pre = document.createElement('pre');
    pre.id = 'MARKER';
    pre.textContent = JSON.stringify(res);
    document.body.appendChild(pre);
  }
  window.addEventListener('load', function () {
    if (window.MathJax && MathJax.Hub) {
      MathJax.Hub.Register.StartupHook('End', function () { MathJax.Hub.Queue(report); });
    } else {
      report();
    }
  });
})();
</script>""".replace("MARKER", MARKER)


class ProbingHandler(http.server.SimpleHTTPRequestHandler):
    """Serves the built site; adds :data:`PROBE` before ``</body>`` of every HTML page."""

    def log_message(self, format, *args):  # noqa: A002 (the base class's name)
        pass

    def send_head(self):
        path = Path(self.translate_path(self.path))
        if path.is_dir():
            path = path / "index.html"
        if path.suffix != ".html" or not path.is_file():
            return super().send_head()
        body = path.read_text(encoding="utf-8").replace("</body>", PROBE + "</body>", 1)
        data = body.encode("utf-8")
        self.send_response(200)
        self.send_header("Content-Type", "text/html; charset=utf-8")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        return io.BytesIO(data)


def serve(site: Path) -> tuple[http.server.ThreadingHTTPServer, str]:
    """Serve ``site`` on 127.0.0.1 (a free port) in a daemon thread; return server and URL."""
    handler = functools.partial(ProbingHandler, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, f"http://127.0.0.1:{server.server_address[1]}/"


def find_browser() -> str:
    """The Chromium executable, or a clear error saying how to install it."""
    for name in BROWSERS:
        if exe := shutil.which(name):
            return exe
    raise SystemExit("check_browser: no Chromium found; install it with `apt-get install chromium`")


def _chromium(browser: str, *args: str, timeout: float) -> subprocess.CompletedProcess:
    cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
           "--window-size=1280,1600", "--virtual-time-budget=20000", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False)


def probe_page(browser: str, url: str, timeout: float = 90.0) -> dict:
    """Load ``url`` in headless Chromium and return the probe's measurements."""
    proc = _chromium(browser, "--dump-dom", url, timeout=timeout)
    match = re.search(rf'<pre id="{MARKER}">(.*?)</pre>', proc.stdout, re.S)
    if match is None:
        return {"error": f"no measurements in the page (chromium rc {proc.returncode}): "
                         f"{proc.stderr.strip()[-300:]}"}
    return json.loads(match.group(1).replace("&quot;", '"').replace("&amp;", "&"))


def verdict(res: dict) -> list[str]:
    """The failures of one page's measurements (an empty list when it passes)."""
    if "error" in res:
        return [res["error"]]
    problems = []
    if res["math_sources"] and not res["mathjax"]:
        problems.append("MathJax did not load")
    if res["math_rendered"] < res["math_sources"]:
        problems.append(f"only {res['math_rendered']} of {res['math_sources']} equations typeset")
    if res["math_errors"]:
        problems.append(f"{res['math_errors']} MathJax errors")
    if res.get("escaped_sources"):
        problems.append(f"{res['escaped_sources']} equations with HTML entities (&amp;) in the TeX")
    if res["raw_display_delimiters"]:
        problems.append(f"{res['raw_display_delimiters']} raw $$ left in the text")
    if res["broken_images"]:
        problems.append(f"figures not loaded: {res['broken_images']}")
    return problems


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pages", nargs="*", default=list(DEFAULT_PAGES),
                    help="site paths to check (default: %(default)s)")
    ap.add_argument("--no-build", action="store_true", help="check the existing site/")
    ap.add_argument("--site", type=Path, default=ROOT / "site")
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "browser-check",
                    help="folder for the screenshots and results.json")
    args = ap.parse_args(argv)
    browser = find_browser()
    if not args.no_build:
        subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--quiet",
                        "--site-dir", str(args.site)], cwd=ROOT, check=True)
    args.out.mkdir(parents=True, exist_ok=True)
    server, base = serve(args.site)
    results, failed = {}, False
    try:
        for page in args.pages:
            url = base + page.lstrip("/")
            res = probe_page(browser, url)
            shot = args.out / (page.strip("/").replace("/", "_") or "index")
            _chromium(browser, f"--screenshot={shot}.png", url, timeout=90.0)
            problems = verdict(res)
            failed |= bool(problems) or res.get("math_sources", 0) + res.get("images", 0) == 0
            res["problems"] = problems
            results[page] = res
            state = "FAIL" if problems else "ok"
            print(f"{state:4} {page}: {res.get('math_rendered', 0)}/{res.get('math_sources', 0)} "
                  f"equations typeset, {res.get('images_loaded', 0)}/{res.get('images', 0)} "
                  f"figures loaded, screenshot {shot}.png" + "".join(f"\n     {p}"
                                                                   for p in problems))
    finally:
        server.shutdown()
    (args.out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    print("browser check:", "FAIL" if failed else "PASS")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

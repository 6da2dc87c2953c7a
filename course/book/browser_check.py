r"""Open every page of the built book in headless Chromium and check what a reader sees.

    python course/book/browser_check.py BOOK_DIR [--screenshot PAGE.html[#ANCHOR]:OUT.png ...]

For each ``*.html`` page of ``BOOK_DIR``, in its sub-folders too (the repository pages under
``docs/``, the API reference under ``api/``; not Sphinx's own ``_static``, ``_sources``, index
and search pages) (as written by ``python -m ptsmc book --out BOOK_DIR``)
the page is loaded from a local HTTP server on 127.0.0.1 (inside a same-origin iframe of a small
harness page, so that its DOM can be read) and, after MathJax has typeset it, the check asserts:

- every ``<img>`` loaded (``complete`` and a non-zero ``naturalWidth``);
- no raw ``$$``, ``\\(`` or ``\\[`` is left in the visible text (outside code blocks), and a page
  whose source has math has MathJax output (``mjx-container``);
- every resource the page loaded came from the local server (nothing from the internet), and the
  server answered every request (no 404).

Each ``--screenshot`` (repeatable) saves what a reader sees of a page, scrolled to ``#ANCHOR``
when one is given: a section's id, or ``img-N`` for the page's N-th image (from 0). Chromium is
Debian's ``chromium`` package; the script installs it with ``apt-get`` if it is missing (root).
Exit status 0 when every page passes, 1 otherwise; one line per page.
"""

from __future__ import annotations

import argparse
import http.server
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import urllib.parse
from pathlib import Path

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run"]

HARNESS = r"""<!doctype html><html><head><meta charset="utf-8"><title>check</title></head>
<body><iframe id="f" style="width:1200px;height:900px"></iframe><pre id="result"></pre>
<script>
const pages = __PAGES__;
const out = [];
const sleep = ms => new Promise(r => setTimeout(r, ms));
async function one(page) {
  const f = document.getElementById("f");
  await new Promise(res => { f.onload = res; f.src = page; });
  const w = f.contentWindow, d = f.contentDocument;
  for (let k = 0; k < 200 && !(w.MathJax && w.MathJax.startup && w.MathJax.startup.promise); k++)
    await sleep(50);
  if (w.MathJax && w.MathJax.startup && w.MathJax.startup.promise) {
    try { await w.MathJax.startup.promise; } catch (e) {}
  }
  const imgs = Array.from(d.images);
  for (let k = 0; k < 200 && !imgs.every(i => i.complete); k++) await sleep(50);
  const clone = d.body.cloneNode(true);
  clone.querySelectorAll("pre, code, script, style, .highlight").forEach(e => e.remove());
  const text = clone.innerText || clone.textContent;
  const res = w.performance.getEntriesByType("resource").map(e => e.name);
  return {page: page, images: imgs.length,
          broken: imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src),
          raw_dollars: (text.match(/\$\$/g) || []).length,
          raw_tex: (text.match(/\\\(|\\\[/g) || []).length,
          mathjax: d.querySelectorAll("mjx-container").length,
          math_source: d.querySelectorAll(".math, span.math, div.math").length,
          foreign: res.concat([w.location.href]).filter(u => !u.startsWith(location.origin))};
}
(async () => {
  for (const p of pages) out.push(await one(p));
  document.getElementById("result").textContent = JSON.stringify(out);
  document.title = "DONE";
})();
</script></body></html>"""


SHOT = r"""<!doctype html><html><head><meta charset="utf-8"><style>body{margin:0}</style></head>
<body><iframe id="f" style="width:1280px;height:1600px;border:0"></iframe><script>
const q = new URLSearchParams(location.search), f = document.getElementById("f");
f.onload = () => setTimeout(() => {
  const a = q.get("anchor") || "", d = f.contentDocument;
  const el = a.startsWith("img-") ? d.images[parseInt(a.slice(4))] : a && d.getElementById(a);
  if (el) f.contentWindow.scrollTo(0, el.getBoundingClientRect().top + f.contentWindow.scrollY);
}, 3000);
f.src = q.get("page");
</script></body></html>"""


def ensure_chromium() -> str:
    """Return the Chromium binary, installed with apt-get (Debian's ``chromium``) if missing."""
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    subprocess.run(["apt-get", "update", "-q"], check=True, env=env, stdout=subprocess.DEVNULL)
    subprocess.run(["apt-get", "install", "-y", "-q", "chromium"], check=True, env=env,
                   stdout=subprocess.DEVNULL)
    path = shutil.which("chromium")
    if not path:
        raise SystemExit("chromium is not on PATH after apt-get install chromium")
    return path


def _server(root: Path, harness: str):
    pages = {"/__check__.html": harness, "/__shot__.html": SHOT}
    missing: list[str] = []

    class Handler(http.server.SimpleHTTPRequestHandler):
        def __init__(self, *a, **k):
            super().__init__(*a, directory=str(root), **k)

        def do_GET(self):  # noqa: N802 -- the http.server API
            name = self.path.split("?", 1)[0]
            if name in pages:
                data = pages[name].encode()
                self.send_response(200)
                self.send_header("Content-Type", "text/html; charset=utf-8")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)
                return
            super().do_GET()

        def send_error(self, code, message=None, explain=None):
            if code == 404:
                missing.append(self.path)
            super().send_error(code, message, explain)

        def log_message(self, *args):  # quiet
            pass

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    return httpd, missing


def check(book: Path, timeout: float = 300.0, screenshots: list[tuple[str, Path]] = ()) -> list:
    """Run the browser check on every page of ``book``; return one result dict per page."""
    pages = sorted(p.relative_to(book).as_posix() for p in book.rglob("*.html")
                   if p.name not in ("genindex.html", "search.html")
                   and not any(part.startswith("_") for part in p.relative_to(book).parts))
    if not pages:
        raise SystemExit(f"no pages (*.html) in {book}")
    chromium = ensure_chromium()
    httpd, missing = _server(book, HARNESS.replace("__PAGES__", json.dumps(pages)))
    base = f"http://127.0.0.1:{httpd.server_address[1]}"
    try:
        with tempfile.TemporaryDirectory(prefix="ptsmc-chromium-") as profile:
            cmd = [chromium, *FLAGS, f"--user-data-dir={profile}", "--virtual-time-budget=120000",
                   "--run-all-compositor-stages-before-draw", "--dump-dom",
                   f"{base}/__check__.html"]
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
            for page, png in screenshots:
                name, _, anchor = page.partition("#")
                url = f"{base}/__shot__.html?{urllib.parse.urlencode({'page': name, 'anchor': anchor})}"
                subprocess.run([chromium, *FLAGS, f"--user-data-dir={profile}",
                                "--window-size=1280,1600", "--virtual-time-budget=30000",
                                f"--screenshot={png}", url],
                               capture_output=True, timeout=timeout)
    finally:
        httpd.shutdown()
    dom = proc.stdout
    start = dom.find('<pre id="result">')
    if start < 0 or "DONE" not in dom:
        raise SystemExit(f"the harness did not finish (chromium exit {proc.returncode}): "
                         f"{proc.stderr.strip().splitlines()[-1:] or 'no message'}")
    import html as html_mod

    body = dom[start + len('<pre id="result">'):dom.index("</pre>", start)]
    results = json.loads(html_mod.unescape(body))
    for r in results:
        r["missing"] = [m for m in missing]
    return results


def verdict(r: dict) -> list[str]:
    """List the problems of one page result (empty: the page passes)."""
    bad = []
    if r["broken"]:
        bad.append(f"{len(r['broken'])} image(s) did not load: {r['broken'][:2]}")
    if r["raw_dollars"]:
        bad.append(f"{r['raw_dollars']} raw $$ left in the text")
    if r["raw_tex"]:
        bad.append(f"{r['raw_tex']} raw \\( or \\[ left in the text (math not typeset)")
    if r["math_source"] and not r["mathjax"]:
        bad.append("math in the page but no MathJax output")
    if r["foreign"]:
        bad.append(f"loaded from outside: {r['foreign'][:2]}")
    return bad


def main(argv=None) -> int:
    """Check every page of a built book; print one line per page; return the exit status."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("book", type=Path, help="the built book folder")
    p.add_argument("--screenshot", action="append", default=[],
                   help="PAGE.html[#ANCHOR]:OUT.png, a screenshot (repeatable)")
    args = p.parse_args(argv)
    shots = []
    for item in args.screenshot:
        page, png = item.split(":", 1)
        shots.append((page, Path(png).resolve()))
    results = check(args.book.resolve(), screenshots=shots)
    missing = sorted({m for m in (results[0]["missing"] if results else [])
                      if m != "/favicon.ico"})  # the browser asks for it; a book needs none
    failed = 0
    for r in results:
        bad = verdict(r)
        failed += bool(bad)
        status = "FAIL " + "; ".join(bad) if bad else "ok"
        print(f"{r['page']}: {r['images']} images, {r['mathjax']} formulas: {status}")
    if missing:
        print(f"404 from the local server: {missing[:5]}")
    print(f"{len(results) - failed} passed, {failed + bool(missing)} failed")
    return 1 if failed or missing else 0


if __name__ == "__main__":
    sys.exit(main())

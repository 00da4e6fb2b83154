"""Open every page of the built site in a real browser (headless Chromium) and check it.

Usage (after ``python -m sphinx -W --keep-going -b html docs docs/_build/html``)::

    python tools/check_docs_browser.py --screenshots ci-artefacts/screenshots

The site is served from ``docs/_build/html`` (``--site``) by a local ``http.server`` and opened
with Playwright driving Debian's ``/usr/bin/chromium`` (``--chromium``; ``apt-get install -y
chromium``). Every page fails the check on:

- a console error or an uncaught exception;
- a request outside the local server (it is blocked: the site must need no CDN) or a local
  file that is missing (HTTP status >= 400);
- a broken image (``naturalWidth`` 0);
- anything wider than the text column: the column's ``scrollWidth`` beyond its
  ``clientWidth``, or an element whose box ends right of the column, unless it sits inside a
  code box that scrolls horizontally by design (``pre``, a highlight block, a notebook output,
  a MathJax equation) whose own box fits; any other box that needs scrolling (a table too
  wide for its wrapper) fails too;
- maths that MathJax did not render: a ``.math`` element without an ``mjx-container``, or a
  TeX error (``mjx-merror``);
- a tutorial page (``tutorials/*.html``) without an output image.

It writes three screenshots to ``--screenshots``: the index, a tutorial page at its first figure
and a page at its first displayed equation; prints the page count, the pages with figures, the
pages with maths and every failure; exits 1 on any failure.
"""

from __future__ import annotations

import argparse
import functools
import http.server
import sys
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING
from urllib.parse import urlsplit

if TYPE_CHECKING:
    from playwright.sync_api import BrowserContext, Route

ROOT = Path(__file__).resolve().parent.parent

# Runs in the page: what overflows the text column (div[role=main]), the broken images, the
# maths, the figures. An offender inside an offender is not reported again.
PAGE_SCRIPT = """
() => {
  const main = document.querySelector('div[role="main"]') || document.body;
  const right = main.getBoundingClientRect().right + 1;
  const describe = (e) => {
    const cls = e.className && typeof e.className === 'string'
      ? '.' + e.className.trim().split(/\\s+/).join('.') : '';
    const text = (e.textContent || '').trim().replace(/\\s+/g, ' ').slice(0, 60);
    return `${e.tagName.toLowerCase()}${cls} "${text}"`;
  };
  // Only code scrolls by design: pre, highlight blocks, notebook outputs, MathJax's display
  // equations. Anything else must fit the column (a scrolled table is reported).
  const SCROLLER = 'pre, div[class^="highlight"], div.cell_output, div.output, mjx-container';
  const clippedBy = (e) => {
    for (let a = e.parentElement; a && a !== main.parentElement; a = a.parentElement) {
      if (a.matches(SCROLLER) && getComputedStyle(a).overflowX !== 'visible'
          && a.getBoundingClientRect().right <= right) {
        return true;
      }
    }
    return false;
  };
  const wide = [];
  const offenders = new Set();
  for (const e of main.querySelectorAll('*')) {
    const box = e.getBoundingClientRect();
    if (box.width === 0 || box.right <= right || clippedBy(e)) continue;
    offenders.add(e);
    if (offenders.has(e.parentElement)) continue;
    wide.push(`${describe(e)} ends at ${Math.round(box.right)} px, the column at ${Math.round(right)} px`);
  }
  for (const a of main.querySelectorAll('*')) {
    if (!a.matches(SCROLLER) && a.scrollWidth > a.clientWidth + 1 && a.clientWidth > 0
        && getComputedStyle(a).overflowX !== 'visible') {
      wide.push(`${describe(a)} scrolls: scrollWidth ${a.scrollWidth} > clientWidth ${a.clientWidth}`);
    }
  }
  if (main.scrollWidth > main.clientWidth + 1) {
    wide.push(`the column scrolls: scrollWidth ${main.scrollWidth} > clientWidth ${main.clientWidth}`);
  }
  const images = Array.from(main.querySelectorAll('img'));
  const maths = Array.from(main.querySelectorAll('.math'));
  return {
    wide: wide,
    broken: images.filter((i) => !i.complete || i.naturalWidth === 0).map((i) => i.src),
    figures: images.filter((i) => i.naturalWidth > 0).length,
    outputImages: main.querySelectorAll('div.cell_output img').length,
    maths: maths.length,
    unrendered: maths.filter((m) => !m.querySelector('mjx-container')).map(describe),
    texErrors: Array.from(main.querySelectorAll('mjx-merror')).map(describe),
  };
}
"""
# Waits for MathJax's first typesetting (a page without maths does not load MathJax).
WAIT_FOR_MATHJAX = """
() => (window.MathJax && MathJax.startup && MathJax.startup.promise)
  ? MathJax.startup.promise.then(() => true) : false
"""


@dataclass
class Report:
    pages: int = 0
    with_figures: list[str] = field(default_factory=list)
    with_maths: list[str] = field(default_factory=list)
    blocked: list[str] = field(default_factory=list)
    failures: list[str] = field(default_factory=list)


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: object) -> None:  # the base's signature
        pass


def serve(site: Path) -> http.server.ThreadingHTTPServer:
    """A local HTTP server of ``site`` on a free port, in a daemon thread."""
    handler = functools.partial(QuietHandler, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


def check_site(site: Path, screenshots: Path, chromium: str) -> Report:
    from playwright.sync_api import sync_playwright

    pages = sorted(p.relative_to(site).as_posix() for p in site.rglob("*.html"))
    pages = [p for p in pages if not p.startswith(("_static/", "_sources/", "_images/"))]
    server = serve(site)
    base = f"http://127.0.0.1:{server.server_address[1]}/"
    report = Report(pages=len(pages))
    shots: dict[str, str] = {}
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=chromium, headless=True)
            context = browser.new_context(viewport={"width": 1280, "height": 900})
            for name in pages:
                problems = check_page(context, base, name, report)
                report.failures += [f"{name}: {p}" for p in problems]
            for label, name, target in choose_screenshots(report):
                shots[label] = name
                page = context.new_page()
                page.route("**/*", lambda route: block_external(route, base, []))
                page.goto(base + name, wait_until="load")
                page.evaluate(WAIT_FOR_MATHJAX)
                found = page.locator(target) if target else None
                if found and found.count():  # the first displayed equation, else inline maths
                    found.first.scroll_into_view_if_needed()
                screenshots.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(screenshots / f"{label}.png"))
                page.close()
            browser.close()
    finally:
        server.shutdown()
    for label, name in shots.items():
        print(f"screenshot {screenshots / (label + '.png')}: {name}")
    return report


def block_external(route: Route, base: str, blocked: list[str]) -> None:
    url = route.request.url
    if url.startswith(base) or urlsplit(url).scheme in ("data", "blob", "about"):
        route.continue_()
    else:
        blocked.append(url)
        route.abort()


def check_page(context: BrowserContext, base: str, name: str, report: Report) -> list[str]:
    """Open one page; the list of what is wrong with it."""
    problems: list[str] = []
    blocked: list[str] = []
    page = context.new_page()
    page.route("**/*", lambda route: block_external(route, base, blocked))
    page.on("console", lambda m: m.type == "error" and problems.append(f"console: {m.text}"))
    page.on("pageerror", lambda e: problems.append(f"exception: {e}"))
    page.on(
        "response",
        lambda r: r.status >= 400 and problems.append(f"HTTP {r.status}: {r.url}"),
    )
    page.goto(base + name, wait_until="load")
    page.evaluate(WAIT_FOR_MATHJAX)
    found = page.evaluate(PAGE_SCRIPT)
    page.close()
    problems += [f"blocked external request: {url}" for url in blocked]
    report.blocked += blocked
    problems += [f"wider than the column: {w}" for w in found["wide"]]
    problems += [f"broken image: {src}" for src in found["broken"]]
    problems += [f"maths not rendered: {m}" for m in found["unrendered"]]
    problems += [f"TeX error: {m}" for m in found["texErrors"]]
    if name.startswith("tutorials/") and found["outputImages"] == 0:
        problems.append("a tutorial page without an output image (were the tutorials executed?)")
    if found["figures"]:
        report.with_figures.append(name)
    if found["maths"]:
        report.with_maths.append(name)
    return problems


def choose_screenshots(report: Report) -> list[tuple[str, str, str]]:
    """(file label, page, what to scroll to): the index, a tutorial figure, displayed maths."""
    chosen = [("index", "index.html", "")]
    tutorials = [p for p in report.with_figures if p.startswith("tutorials/")]
    if tutorials:
        chosen.append(("tutorial-figure", tutorials[0], "div.cell_output img"))
    if report.with_maths:
        chosen.append(("maths", report.with_maths[0], "div.math, .math"))
    return chosen


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--site", type=Path, default=ROOT / "docs" / "_build" / "html")
    parser.add_argument("--screenshots", type=Path, required=True, help="folder for the PNGs")
    parser.add_argument("--chromium", default="/usr/bin/chromium", help="the browser to drive")
    args = parser.parse_args(argv)
    if not (args.site / "index.html").is_file():
        parser.error(f"no built site in {args.site}: build the docs first")
    if not Path(args.chromium).is_file():
        parser.error(f"no browser at {args.chromium}: apt-get install -y chromium")
    report = check_site(args.site.resolve(), args.screenshots, args.chromium)
    print(f"pages: {report.pages}")
    print(f"pages with figures: {len(report.with_figures)}")
    print(f"pages with maths: {len(report.with_maths)}")
    print(f"external requests (blocked): {len(report.blocked)}")
    for failure in report.failures:
        print(f"FAIL {failure}")
    print(f"result: {'FAILED' if report.failures else 'ok'} ({len(report.failures)} failures)")
    return 1 if report.failures else 0


if __name__ == "__main__":
    sys.exit(main())

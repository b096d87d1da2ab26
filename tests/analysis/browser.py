"""Open an HTML report in headless Chromium (Debian's ``chromium``, driven by playwright, which never
downloads a browser of its own here) and record what a reader's browser would complain about.

    python -m tests.analysis.browser REPORT.html SCREENSHOT.png   # a screenshot, as docs/ keeps one
"""

from __future__ import annotations

import contextlib
import os
import shutil
import sys
import tempfile
from pathlib import Path

#: Debian's chromium package; `.ci/run` installs it when missing
CHROMIUM = os.environ.get("AEROKIT_CHROMIUM", "/usr/bin/chromium")
#: what a headless browser needs here as root, and nothing that reaches the network by itself
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
VIEWPORT = {"width": 1500, "height": 1000}


def chromium() -> str | None:
    """The Chromium executable, or None when it is not installed."""
    return CHROMIUM if Path(CHROMIUM).is_file() else shutil.which("chromium")


class Page:
    """A page of a report opened in Chromium: ``page`` (playwright), ``errors`` (console errors and
    uncaught exceptions) and ``requests`` (every request that left the file: none is allowed, each
    one is refused)."""

    def __init__(self, page):
        self.page = page
        self.errors: list[str] = []
        self.requests: list[str] = []


@contextlib.contextmanager
def open_report(path: str | Path, timeout_ms: float = 60_000):
    """Open ``path`` in a fresh headless Chromium profile; yields a :class:`Page` once Bokeh has
    drawn every figure."""
    from playwright.sync_api import sync_playwright

    exe = chromium()
    if exe is None:
        raise FileNotFoundError(f"{CHROMIUM} not found: install Debian's chromium package")
    with tempfile.TemporaryDirectory(prefix="aerokit-chromium-") as profile, sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(profile, executable_path=exe, headless=True, args=FLAGS,
                                                   viewport=VIEWPORT)
        try:
            page = ctx.new_page()
            out = Page(page)
            page.on("console", lambda m: out.errors.append(f"console {m.type}: {m.text}") if m.type == "error"
                    else None)
            page.on("pageerror", lambda exc: out.errors.append(f"uncaught: {exc}"))

            def refuse(route):
                out.requests.append(route.request.url)
                route.abort()

            page.route(lambda url: not url.startswith(("file:", "data:", "blob:", "about:")), refuse)
            page.goto(Path(path).resolve().as_uri())
            wait_drawn(page, timeout_ms)
            yield out
        finally:
            ctx.close()


def wait_drawn(page, timeout_ms: float) -> None:
    """Wait until every Bokeh view of the page has been painted (Bokeh's own ``is_idle``)."""
    page.wait_for_function(
        "() => window.Bokeh && Bokeh.documents.length > 0 && Bokeh.documents.every(d => d.is_idle) && "
        "Object.keys(Bokeh.index).length > 0", timeout=timeout_ms)
    page.wait_for_timeout(300)  # the last animation frame


def main(argv: list[str]) -> int:
    """Write a screenshot of the report's linked figures, the mouse over the speed trace."""
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    report, shot = argv
    with open_report(report) as pg:
        page = pg.page
        page.locator("#fig-run_toggles").evaluate("e => e.scrollIntoView()")  # the runs' boxes, then the figures
        box = page.locator("#fig-traces").bounding_box()
        page.mouse.move(box["x"] + 0.52 * box["width"], box["y"] + 150)
        page.wait_for_timeout(500)
        page.screenshot(path=shot)
        problems = pg.errors + [f"request {u}" for u in pg.requests]
    for p in problems:
        print(p, file=sys.stderr)
    print(shot)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""A built book opened in headless Chromium (the system's package, driven by playwright):
every page it links to is loaded, and what a reader would meet is collected as problems.

`read_book` starts at the site's `index.html` and follows every link that stays in the
site. On each page it records the console's errors and the page's uncaught exceptions, the
images whose natural width is 0 once every image has loaded (lazy ones are made eager), the
internal links whose file is missing or whose anchor the target page lacks, any request
for a file that fails, and any request outside `file://` (which it blocks: the site must
show offline).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import unquote, urlsplit

CHROMIUM_ARGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync")
"""Chromium's switches: headless, as root, nothing fetched on its own account."""

PAGE_STATE = """async () => {
  const images = Array.from(document.images);
  images.forEach(image => { image.loading = "eager"; });
  await Promise.all(images.map(image => image.complete ? null :
    new Promise(done => { image.addEventListener("load", done);
                          image.addEventListener("error", done); })));
  return {
    images: images.map(image => [image.currentSrc || image.src, image.naturalWidth]),
    links: Array.from(document.querySelectorAll("a[href]"), a => a.href),
    anchors: Array.from(document.querySelectorAll("[id], a[name]"),
                        e => e.id || e.getAttribute("name")),
    text: document.body.innerText,
    formulas: document.getElementsByTagName("math").length,
  };
}"""
"""What is read of a loaded page: its images with their natural widths, the targets of its
links, the anchors it holds, its text and its number of MathML formulas."""

REFRESH = re.compile(r'<meta http-equiv="refresh" content="0; url=([^"]+)"')
"""A page that sends the browser on at once, and where."""


@dataclass
class Page:
    """One page as the browser showed it."""

    path: Path
    """The page's file."""
    images: list[tuple[str, int]]
    """Each image's address and natural width."""
    anchors: set[str]
    """The ids and names a link's fragment can point to."""
    text: str
    """The text the page shows."""
    formulas: int = 0
    """How many MathML formulas it holds."""


@dataclass
class Book:
    """What `read_book` found: the pages it loaded and the problems it met."""

    pages: dict[Path, Page] = field(default_factory=dict)
    """The pages loaded, by file."""
    problems: list[str] = field(default_factory=list)
    """Each problem, naming its page."""


def local_path(url: str) -> tuple[Path, str]:
    """The file and the fragment of a `file://` address."""
    parts = urlsplit(url)
    return Path(unquote(parts.path)), unquote(parts.fragment)


def read_book(site: Path, chromium: Path, profile: Path,
              screenshots: dict[str, Path] | None = None) -> Book:
    """Open every page of the site `site` reachable from its index.html in the Chromium
    `chromium`, with the empty user-data folder `profile`; `screenshots` maps a page's
    path from `site` to the PNG to take of it."""
    from playwright.sync_api import sync_playwright

    site = site.resolve()
    book, wanted, outside = Book(), {}, []
    with sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(
            str(profile), executable_path=str(chromium), headless=True,
            args=list(CHROMIUM_ARGS), chromium_sandbox=False)
        context.route(re.compile(r"^(?!file:)"),
                      lambda route: (outside.append(route.request.url), route.abort()))
        page = context.new_page()
        errors: list[str] = []
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(f"uncaught: {e}"))
        page.on("requestfailed", lambda r: errors.append(f"request failed: {r.url}")
                if r.url.startswith("file:") else None)
        queue = [site / "index.html"]
        while queue:
            path = queue.pop()
            if path in book.pages:
                continue
            errors.clear()
            name = path.relative_to(site).as_posix()
            page.goto(path.as_uri(), wait_until="load")
            redirect = REFRESH.search(path.read_text(encoding="utf-8", errors="replace"))
            if redirect:  # the site's index.html: the browser must arrive at its target
                target = (path.parent / redirect.group(1)).resolve()
                page.wait_for_url(target.as_uri(), timeout=10_000)
                page.wait_for_load_state("load")
                book.pages[path] = Page(path, [], set(), "")
                book.problems += [f"{name}: console: {e}" for e in errors]
                queue.append(target)
                continue
            state = page.evaluate(PAGE_STATE)
            if screenshots and name in screenshots:
                page.screenshot(path=str(screenshots[name]), full_page=True)
            book.pages[path] = Page(path, [tuple(i) for i in state["images"]],
                                    set(state["anchors"]), state["text"], state["formulas"])
            book.problems += [f"{name}: console: {e}" for e in errors]
            book.problems += [f"{name}: image not shown: {src}"
                              for src, width in state["images"] if width == 0]
            for link in state["links"]:
                if not link.startswith("file:"):
                    continue
                target, fragment = local_path(link)
                if not target.is_relative_to(site):
                    book.problems.append(f"{name}: link out of the site: {link}")
                elif not target.is_file():
                    book.problems.append(f"{name}: link to a missing file: {link}")
                elif target.suffix == ".html":
                    queue.append(target)
                    if fragment:
                        wanted.setdefault(target, set()).add((name, fragment))
        context.close()
    for target, sources in wanted.items():
        for name, fragment in sorted(sources):
            if fragment not in book.pages[target].anchors:
                book.problems.append(f"{name}: link to a missing anchor: "
                                     f"{target.relative_to(site).as_posix()}#{fragment}")
    book.problems += [f"fetched from the network: {url}" for url in outside]
    return book
